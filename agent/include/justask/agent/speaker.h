#pragma once
// The speaker (EnvDrop style): reads a trajectory (at every step the 36 view features and the
// feature of the action taken) and writes its instruction. Used by pre-exploration to label
// paths sampled in a new environment. Encoder: an LSTM over the action features, attention
// over the 36 views at each step, a bidirectional LSTM over both; decoder: an LSTM over the
// words with attention over the encoded steps, trained with teacher forcing.

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <string>
#include <vector>

#include "justask/agent/model.h"

namespace justask::agent {

struct SpeakerConfig {
  int vocabSize = 0;        ///< words, <BOS> included
  int featureSize = 2048;   ///< D of the image features; 0 = blind
  int angleSize = 128;
  int wordEmbedding = 256;
  int hidden = 512;
  double dropout = 0.5;
  int maxLength = 80;       ///< longest instruction generated (words + <EOS>)

  int viewFeatureSize() const { return featureSize + angleSize; }
  nlohmann::json toJson() const;
  /// Reads the keys present over the defaults; unknown keys or bad values name the key.
  static SpeakerConfig fromJson(const nlohmann::json& j);
};

struct SpeakerImpl : torch::nn::Module {
  explicit SpeakerImpl(const SpeakerConfig& config);

  /// views [B, T, 36, F], actions [B, T, F], lengths [B] (steps; int64). Returns the encoded
  /// steps [B, T, hidden] and the mask [B, T] (true past a trajectory's end).
  std::pair<torch::Tensor, torch::Tensor> encode(const torch::Tensor& views, const torch::Tensor& actions,
                                                 const torch::Tensor& lengths);
  /// Teacher forcing: word logits [B, L, vocab] for the input tokens [B, L].
  torch::Tensor decode(const torch::Tensor& tokens, const torch::Tensor& context, const torch::Tensor& mask);
  /// Greedy decoding from <BOS> until <EOS> or maxLength: token ids without <BOS> / <EOS>.
  std::vector<std::vector<int64_t>> generate(const torch::Tensor& context, const torch::Tensor& mask, int64_t bos,
                                             int64_t eos);

  const SpeakerConfig& config() const { return config_; }

  SpeakerConfig config_;
  torch::nn::LSTM actionLstm{nullptr}, postLstm{nullptr}, decoderLstm{nullptr};
  SoftDotAttention viewAttention{nullptr}, wordAttention{nullptr};
  torch::nn::Embedding embedding{nullptr};
  torch::nn::Linear projection{nullptr};
  torch::nn::Dropout drop{nullptr};

 private:
  // Attention of the decoder outputs [B, L, H] over the context: tanh(W [weighted; out]).
  torch::Tensor attendWords(const torch::Tensor& out, const torch::Tensor& context, const torch::Tensor& mask);
};
TORCH_MODULE(Speaker);

/// Speaker files (`*.pt`): a libtorch archive with `weights` and `meta` (JSON: `format`
/// "justask-speaker-1", `model` (SpeakerConfig keys), training facts). Written atomically.
void saveSpeaker(const std::string& path, Speaker& speaker, nlohmann::json meta);
struct LoadedSpeaker {
  Speaker speaker{nullptr};
  nlohmann::json meta;
};
/// Throws IoError / FormatError naming the file.
LoadedSpeaker loadSpeaker(const std::string& path);

}  // namespace justask::agent
