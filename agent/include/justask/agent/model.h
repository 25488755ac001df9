#pragma once
// The EnvDrop base agent (docs/CONVENTIONS.md, "EnvDrop base agent"): a bidirectional LSTM
// instruction encoder and an attentive LSTMCell decoder that scores candidate views, plus the
// A2C critic. Sizes come from ModelConfig; the defaults are EnvDrop's.
//
// What a user of the model needs is here: the config, encode / step / value and the state
// they pass. The speed plumbing stays behind it: the decoder step over features read in place
// (GatheredContext) and the collected context gradient (ContextGradient) are declared in
// fixed_context_attention.h, the encoder's deferred backward pass in encoder_backward.h.

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <memory>
#include <string>

namespace justask::agent {

class ContextGradient;   // fixed_context_attention.h
struct GatheredContext;  // fixed_context_attention.h

struct ModelConfig {
  int vocabSize = 0;        ///< words, <BOS> included (from the vocab file)
  int featureSize = 2048;   ///< D of the image features; 0 = blind (angle features only)
  int angleSize = 128;      ///< angle feature size
  int wordEmbedding = 256;  ///< word embedding
  int hidden = 512;         ///< decoder hidden size; the encoder has hidden/2 per direction
  int actionEmbedding = 64; ///< embedding of the agent's heading/elevation angle feature
  double dropout = 0.5;     ///< dropout on embeddings and hidden states
  double featureDropout = 0.3;  ///< dropout on the image part of view and candidate features
  int maxInstructionLength = 80;

  /// Size of one view / candidate feature: D + angle size.
  int viewFeatureSize() const { return featureSize + angleSize; }
  nlohmann::json toJson() const;
  /// Reads the keys present in `j` over the defaults; unknown keys or bad values throw
  /// InvalidArgument naming the key.
  static ModelConfig fromJson(const nlohmann::json& j);
};

/// h~ = tanh(W [attended; h]) attention (EnvDrop's SoftDotAttention).
struct SoftDotAttentionImpl : torch::nn::Module {
  SoftDotAttentionImpl(int queryDim, int contextDim);
  /// Attention weights-applied context [B, C] and the logits [B, N] (masked positions -inf
  /// when `mask` (true = ignore) is given).
  /// A context that needs no gradient goes through attendFixedContext (with `collect` and
  /// `rows`, its gradient is collected there).
  std::pair<torch::Tensor, torch::Tensor> attend(const torch::Tensor& h, const torch::Tensor& context,
                                                 const torch::Tensor& mask = {},
                                                 const std::shared_ptr<ContextGradient>& collect = nullptr,
                                                 const torch::Tensor& rows = {});
  /// The same over a context read where it lies (fixed_context_attention.h).
  std::pair<torch::Tensor, torch::Tensor> attendGathered(const torch::Tensor& h,
                                                         const c10::intrusive_ptr<GatheredContext>& context,
                                                         const torch::Tensor& mask = {});
  /// tanh(W [attended; h]) and the weights.
  std::pair<torch::Tensor, torch::Tensor> tilde(const torch::Tensor& h, const torch::Tensor& context,
                                                const torch::Tensor& mask = {},
                                                const std::shared_ptr<ContextGradient>& collect = nullptr,
                                                const torch::Tensor& rows = {});
  torch::nn::Linear linearIn{nullptr}, linearOut{nullptr};
};
TORCH_MODULE(SoftDotAttention);

/// The encoder's output for a batch of instructions.
struct EncodedInstructions {
  torch::Tensor context;  ///< [B, L, hidden]
  torch::Tensor mask;     ///< [B, L] bool, true at padding
  torch::Tensor h, c;     ///< decoder initial state [B, hidden]
  /// Set by EncoderBackward: `context` is detached and the decoder's attention collects its
  /// gradient here; contextRows [B] (int64) are the encoder batch rows that the rows of a
  /// compacted `context` come from (compaction selects them along with the context).
  std::shared_ptr<ContextGradient> contextGradient;
  torch::Tensor contextRows;
};

/// The decoder state carried between steps.
struct DecoderState {
  torch::Tensor hTilde;  ///< fed back as the LSTM hidden (EnvDrop)
  torch::Tensor h;       ///< LSTM output (the critic's input)
  torch::Tensor c;
};

struct EnvDropModelImpl : torch::nn::Module {
  explicit EnvDropModelImpl(const ModelConfig& config);

  /// tokens [B, L] int64 (padded with 0), lengths [B] int64 (tokens up to and including EOS).
  EncodedInstructions encode(const torch::Tensor& tokens, const torch::Tensor& lengths);
  /// One decoder step. action [B, angleSize]: the angle feature of the agent's heading;
  /// views [B, 36, F]; candidates [B, K, F]; candidateMask [B, K] true at padding.
  /// Returns the new state and the candidate logits [B, K] (padding -inf).
  std::pair<DecoderState, torch::Tensor> step(const torch::Tensor& action, torch::Tensor views,
                                              torch::Tensor candidates, const torch::Tensor& candidateMask,
                                              const DecoderState& state, const EncodedInstructions& enc);
  /// The same step over view and candidate features that take no gradient, read where they lie
  /// (fixed_context_attention.h; a feature store's rows and angle tables: no copy of them).
  /// `views` has N = 36 entries a row, `candidates` K; D = featureSize, A = angleSize; their
  /// `keep` is ignored: the model draws the feature dropout as byte masks. The same values,
  /// gradients and random draws as step() with the same features as tensors (the same masks
  /// when featureSize is a multiple of 16). Throws InvalidArgument on other shapes.
  std::pair<DecoderState, torch::Tensor> step(const torch::Tensor& action, const GatheredContext& views,
                                              const GatheredContext& candidates, const torch::Tensor& candidateMask,
                                              const DecoderState& state, const EncodedInstructions& enc);
  /// The critic's value of a decoder state [B].
  torch::Tensor value(const DecoderState& state);

  const ModelConfig& config() const { return config_; }

 private:
  // The step between the view attention and the candidate attention: the new state.
  DecoderState decode(const torch::Tensor& a, const torch::Tensor& attended, const DecoderState& state,
                      const EncodedInstructions& enc);
  // A copy of `c` with the feature dropout's mask (in training).
  c10::intrusive_ptr<GatheredContext> withFeatureDropout(const GatheredContext& c, int64_t B, int64_t N,
                                                         const char* what);

 public:

  ModelConfig config_;
  torch::nn::Embedding embedding{nullptr};
  torch::nn::LSTM encoderLstm{nullptr};
  torch::nn::Linear encoderToDecoder{nullptr};
  torch::nn::Sequential actionEmbed{nullptr};
  torch::nn::LSTMCell decoderLstm{nullptr};
  SoftDotAttention featureAttention{nullptr}, instructionAttention{nullptr}, candidateAttention{nullptr};
  torch::nn::Sequential critic{nullptr};
  torch::nn::Dropout drop{nullptr}, featureDrop{nullptr};
};
TORCH_MODULE(EnvDropModel);

/// Number of parameters.
int64_t parameterCount(torch::nn::Module& m);

}  // namespace justask::agent
