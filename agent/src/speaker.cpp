#include "justask/agent/speaker.h"

#include <limits>

#include "justask/agent/model_io.h"
#include "justask/core/error.h"
#include "justask/core/json_util.h"

namespace justask::agent {

nlohmann::json SpeakerConfig::toJson() const {
  return {{"vocab_size", vocabSize}, {"feature_size", featureSize}, {"angle_size", angleSize},
          {"word_embedding", wordEmbedding}, {"hidden", hidden}, {"dropout", dropout}, {"max_length", maxLength}};
}

SpeakerConfig SpeakerConfig::fromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw InvalidArgument("speaker config: expected a JSON object");
  SpeakerConfig c;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const auto& v = it.value();
    auto integer = [&](int& dst, int lo) {
      if (!isIntegerIn(v, lo, std::numeric_limits<int>::max())) {
        throw InvalidArgument("speaker config key '" + k + "': expected an integer >= " + std::to_string(lo) + ", got " +
                              v.dump());
      }
      dst = v.get<int>();
    };
    if (k == "vocab_size") integer(c.vocabSize, 0);
    else if (k == "feature_size") integer(c.featureSize, 0);
    else if (k == "angle_size") integer(c.angleSize, 4);
    else if (k == "word_embedding") integer(c.wordEmbedding, 1);
    else if (k == "hidden") integer(c.hidden, 2);
    else if (k == "max_length") integer(c.maxLength, 2);
    else if (k == "dropout") {
      if (!v.is_number() || v.get<double>() < 0 || v.get<double>() >= 1) {
        throw InvalidArgument("speaker config key 'dropout': expected a number in [0, 1), got " + v.dump());
      }
      c.dropout = v.get<double>();
    } else {
      throw InvalidArgument("speaker config: unknown key '" + k + "'");
    }
  }
  if (c.hidden % 2 != 0) throw InvalidArgument("speaker config key 'hidden': must be even, got " + std::to_string(c.hidden));
  return c;
}

SpeakerImpl::SpeakerImpl(const SpeakerConfig& c) : config_(c) {
  if (c.vocabSize <= 0) throw InvalidArgument("speaker config: vocab_size must be set (> 0)");
  const int F = c.viewFeatureSize(), H = c.hidden;
  actionLstm = register_module("action_lstm", torch::nn::LSTM(torch::nn::LSTMOptions(F, H).batch_first(true)));
  viewAttention = register_module("view_attention", SoftDotAttention(H, F));
  postLstm = register_module(
      "post_lstm", torch::nn::LSTM(torch::nn::LSTMOptions(H + F, H / 2).batch_first(true).bidirectional(true)));
  embedding = register_module(
      "embedding", torch::nn::Embedding(torch::nn::EmbeddingOptions(c.vocabSize, c.wordEmbedding).padding_idx(0)));
  decoderLstm = register_module("decoder_lstm", torch::nn::LSTM(torch::nn::LSTMOptions(c.wordEmbedding, H).batch_first(true)));
  wordAttention = register_module("word_attention", SoftDotAttention(H, H));
  projection = register_module("projection", torch::nn::Linear(H, c.vocabSize));
  drop = register_module("drop", torch::nn::Dropout(c.dropout));
}

std::pair<torch::Tensor, torch::Tensor> SpeakerImpl::encode(const torch::Tensor& views, const torch::Tensor& actions,
                                                            const torch::Tensor& lengths) {
  const int64_t B = actions.size(0), T = actions.size(1), F = actions.size(2);
  auto [h, unusedState] = actionLstm(drop(actions));  // forward only: padding after a path's end cannot leak back
  auto [attended, unusedLogits] =
      viewAttention->attend(drop(h.reshape({B * T, -1})), views.reshape({B * T, 36, F}));
  auto x = drop(torch::cat({h, attended.reshape({B, T, F})}, 2));
  auto packed = torch::nn::utils::rnn::pack_padded_sequence(x, lengths, /*batch_first=*/true, /*enforce_sorted=*/false);
  auto [out, unusedHc] = postLstm->forward_with_packed_input(packed);
  auto [ctx, unusedLengths] = torch::nn::utils::rnn::pad_packed_sequence(out, /*batch_first=*/true, 0.0, T);
  auto mask = torch::arange(T).unsqueeze(0) >= lengths.unsqueeze(1);
  return {drop(ctx), mask};
}

torch::Tensor SpeakerImpl::attendWords(const torch::Tensor& out, const torch::Tensor& context, const torch::Tensor& mask) {
  auto query = wordAttention->linearIn(out);                          // [B, L, H]
  auto logits = torch::bmm(query, context.transpose(1, 2));           // [B, L, T]
  logits = logits.masked_fill(mask.unsqueeze(1), -std::numeric_limits<float>::infinity());
  auto weighted = torch::bmm(torch::softmax(logits, 2), context);    // [B, L, H]
  return torch::tanh(wordAttention->linearOut(torch::cat({weighted, out}, 2)));
}

torch::Tensor SpeakerImpl::decode(const torch::Tensor& tokens, const torch::Tensor& context, const torch::Tensor& mask) {
  auto [out, unusedState] = decoderLstm(drop(embedding(tokens)));
  return projection(drop(attendWords(out, context, mask)));
}

std::vector<std::vector<int64_t>> SpeakerImpl::generate(const torch::Tensor& context, const torch::Tensor& mask,
                                                        int64_t bos, int64_t eos) {
  const int64_t B = context.size(0);
  std::vector<std::vector<int64_t>> words(static_cast<size_t>(B));
  std::vector<char> done(static_cast<size_t>(B), 0);
  auto token = torch::full({B, 1}, bos, torch::kInt64);
  torch::optional<std::tuple<torch::Tensor, torch::Tensor>> state;
  for (int l = 0; l < config_.maxLength; ++l) {
    auto [out, next] = decoderLstm->forward(embedding(token), state);
    state = next;
    auto best = projection(attendWords(out, context, mask)).squeeze(1).argmax(1);
    auto acc = best.accessor<int64_t, 1>();
    bool all = true;
    for (int64_t b = 0; b < B; ++b) {
      if (done[size_t(b)]) continue;
      if (acc[b] == eos) done[size_t(b)] = 1;
      else words[size_t(b)].push_back(acc[b]);
      all = all && done[size_t(b)];
    }
    if (all) break;
    token = best.unsqueeze(1);
  }
  return words;
}

void saveSpeaker(const std::string& path, Speaker& speaker, nlohmann::json meta) {
  meta["model"] = speaker->config().toJson();
  meta["format"] = "justask-speaker-1";
  saveModuleFile(path, *speaker, meta);
}

LoadedSpeaker loadSpeaker(const std::string& path) {
  LoadedSpeaker out;
  out.meta = loadModuleFile(path, "speaker", [&](const nlohmann::json& meta) -> torch::nn::Module& {
    if (meta.value("format", std::string()) != "justask-speaker-1") {
      throw FormatError(path, "header", "not a speaker file (format '" + meta.value("format", std::string()) + "')");
    }
    out.speaker = Speaker(SpeakerConfig::fromJson(meta["model"]));
    return *out.speaker;
  });
  return out;
}

}  // namespace justask::agent
