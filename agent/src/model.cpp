#include "justask/agent/model.h"

#include "justask/agent/deferred_linear.h"
#include "justask/agent/encoder_backward.h"
#include "justask/agent/fixed_context_attention.h"
#include "justask/core/error.h"
#include "justask/core/json_util.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace justask::agent {

namespace F = torch::nn::functional;

nlohmann::json ModelConfig::toJson() const {
  return {{"vocab_size", vocabSize},         {"feature_size", featureSize},
          {"angle_size", angleSize},         {"word_embedding", wordEmbedding},
          {"hidden", hidden},                {"action_embedding", actionEmbedding},
          {"dropout", dropout},              {"feature_dropout", featureDropout},
          {"max_instruction_length", maxInstructionLength}};
}

ModelConfig ModelConfig::fromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw InvalidArgument("model config: expected a JSON object");
  ModelConfig c;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const auto& v = it.value();
    auto integer = [&](int& dst, int lo) {
      if (!isIntegerIn(v, lo, std::numeric_limits<int>::max())) {
        throw InvalidArgument("model config key '" + k + "': expected an integer >= " + std::to_string(lo) +
                              ", got " + v.dump());
      }
      dst = v.get<int>();
    };
    auto prob = [&](double& dst) {
      if (!v.is_number() || v.get<double>() < 0 || v.get<double>() >= 1) {
        throw InvalidArgument("model config key '" + k + "': expected a number in [0, 1), got " + v.dump());
      }
      dst = v.get<double>();
    };
    if (k == "vocab_size") integer(c.vocabSize, 0);  // 0: set from the vocabulary file
    else if (k == "feature_size") integer(c.featureSize, 0);
    else if (k == "angle_size") integer(c.angleSize, 4);
    else if (k == "word_embedding") integer(c.wordEmbedding, 1);
    else if (k == "hidden") integer(c.hidden, 2);
    else if (k == "action_embedding") integer(c.actionEmbedding, 1);
    else if (k == "dropout") prob(c.dropout);
    else if (k == "feature_dropout") prob(c.featureDropout);
    else if (k == "max_instruction_length") integer(c.maxInstructionLength, 2);
    else throw InvalidArgument("model config: unknown key '" + k + "'");
  }
  if (c.hidden % 2 != 0) throw InvalidArgument("model config key 'hidden': must be even, got " + std::to_string(c.hidden));
  return c;
}

SoftDotAttentionImpl::SoftDotAttentionImpl(int queryDim, int contextDim) {
  linearIn = register_module("linear_in", torch::nn::Linear(torch::nn::LinearOptions(queryDim, contextDim).bias(false)));
  linearOut = register_module("linear_out",
                              torch::nn::Linear(torch::nn::LinearOptions(queryDim + contextDim, queryDim).bias(false)));
}

std::pair<torch::Tensor, torch::Tensor> SoftDotAttentionImpl::attend(const torch::Tensor& h,
                                                                     const torch::Tensor& context,
                                                                     const torch::Tensor& mask,
                                                                     const std::shared_ptr<ContextGradient>& collect,
                                                                     const torch::Tensor& rows) {
  auto target = deferredLinear(h, linearIn->weight);  // [B, C]
  // The view and candidate features take no gradient (unless the CNN is fine-tuned): one fused
  // pass per batch row instead of four torch::bmm's (fixed_context_attention.h).
  if (!context.requires_grad()) return attendFixedContext(target, context, mask, collect, rows);
  auto logits = torch::bmm(context, target.unsqueeze(2)).squeeze(2);  // [B, N]
  if (mask.defined()) logits = logits.masked_fill(mask, -std::numeric_limits<float>::infinity());
  auto weights = torch::softmax(logits, 1);
  auto weighted = torch::bmm(weights.unsqueeze(1), context).squeeze(1);  // [B, C]
  return {weighted, logits};
}

std::pair<torch::Tensor, torch::Tensor> SoftDotAttentionImpl::attendGathered(
    const torch::Tensor& h, const c10::intrusive_ptr<GatheredContext>& context, const torch::Tensor& mask) {
  return attendGatheredContext(deferredLinear(h, linearIn->weight), context, mask);
}

std::pair<torch::Tensor, torch::Tensor> SoftDotAttentionImpl::tilde(const torch::Tensor& h,
                                                                    const torch::Tensor& context,
                                                                    const torch::Tensor& mask,
                                                                    const std::shared_ptr<ContextGradient>& collect,
                                                                    const torch::Tensor& rows) {
  auto [weighted, logits] = attend(h, context, mask, collect, rows);
  return {torch::tanh(deferredLinear(torch::cat({weighted, h}, 1), linearOut->weight)), logits};
}

EnvDropModelImpl::EnvDropModelImpl(const ModelConfig& config) : config_(config) {
  if (config.vocabSize <= 0) throw InvalidArgument("model config: vocab_size must be set (> 0)");
  const int F = config.viewFeatureSize();
  const int H = config.hidden;
  embedding = register_module(
      "embedding", torch::nn::Embedding(torch::nn::EmbeddingOptions(config.vocabSize, config.wordEmbedding).padding_idx(0)));
  encoderLstm = register_module(
      "encoder_lstm", torch::nn::LSTM(torch::nn::LSTMOptions(config.wordEmbedding, H / 2).batch_first(true).bidirectional(true)));
  encoderToDecoder = register_module("encoder2decoder", torch::nn::Linear(H, H));
  actionEmbed = register_module("action_embed",
                                torch::nn::Sequential(torch::nn::Linear(config.angleSize, config.actionEmbedding), torch::nn::Tanh()));
  decoderLstm = register_module("decoder_lstm", torch::nn::LSTMCell(config.actionEmbedding + F, H));
  featureAttention = register_module("feature_attention", SoftDotAttention(H, F));
  instructionAttention = register_module("instruction_attention", SoftDotAttention(H, H));
  candidateAttention = register_module("candidate_attention", SoftDotAttention(H, F));
  critic = register_module("critic", torch::nn::Sequential(torch::nn::Linear(H, H), torch::nn::ReLU(),
                                                           torch::nn::Dropout(config.dropout), torch::nn::Linear(H, 1)));
  drop = register_module("drop", torch::nn::Dropout(config.dropout));
  featureDrop = register_module("feature_drop", torch::nn::Dropout(config.featureDropout));
}

namespace {
// Dropout masks: torch's bernoulli_ draws one Mersenne-Twister number per element, which was a
// quarter of a 2048-d training iteration. Here four xorshift128+ generators give four 64-bit
// draws, sixteen 16-bit uniforms, per sixteen elements; an element is kept when its uniform is
// at least round(p * 65536). With SSE2 (every x86-64) two generators run in each of two
// registers and the comparisons are packed straight to mask bytes: the same values as the
// scalar code, eight times as fast, which matters at 2048-d (64 x 36 x 2048 mask bytes a
// decoder step). The generators are seeded by splitmix64 from one number of torch's
// generator, so runs stay reproducible (and resumable).
class DropoutMask {
 public:
  explicit DropoutMask(double p)
      : threshold_(static_cast<int32_t>(std::lround(p * 65536.0))), scale_(float(1.0 / (1.0 - p))) {
    uint64_t seed = uint64_t(torch::randint(std::numeric_limits<int64_t>::max(), {1}, torch::kInt64).item<int64_t>());
    auto splitmix = [&seed] {
      seed += 0x9E3779B97F4A7C15ULL;
      uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      return z ^ (z >> 31);
    };
    for (int k = 0; k < 4; ++k) {
      s0_[k] = splitmix();
      s1_[k] = splitmix() | 1u;  // never the all-zero state
    }
  }
  // Writes 0x00 (dropped) or 0xFF (kept) to m[0, n), n a multiple of 16.
  void fillKeep(uint8_t* m, size_t n) {
    if (threshold_ >= 65536) {  // p = 1: everything dropped
      std::fill(m, m + n, uint8_t(0));
      return;
    }
    size_t j = 0;
#ifdef __SSE2__
    __m128i a0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s0_));
    __m128i a1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s1_));
    __m128i b0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s0_ + 2));
    __m128i b1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s1_ + 2));
    // Signed 16-bit comparisons: u >= t exactly when (u - 32768) >= (t - 32768).
    const __m128i bias = _mm_set1_epi16(int16_t(-32768));
    const __m128i t = _mm_set1_epi16(int16_t(threshold_ - 32768));
    const __m128i ones = _mm_set1_epi16(-1);
    for (; j < n; j += 16) {
      const __m128i ra = step(a0, a1), rb = step(b0, b1);
      const __m128i dropA = _mm_cmpgt_epi16(t, _mm_xor_si128(ra, bias));
      const __m128i dropB = _mm_cmpgt_epi16(t, _mm_xor_si128(rb, bias));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(m + j),
                       _mm_packs_epi16(_mm_xor_si128(dropA, ones), _mm_xor_si128(dropB, ones)));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(s0_), a0);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(s1_), a1);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(s0_ + 2), b0);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(s1_ + 2), b1);
#endif
    for (; j < n; j += 16) {
      for (int k = 0; k < 4; ++k) {
        const uint64_t bits = next(k);
        for (int i = 0; i < 4; ++i) {
          const int32_t u = int32_t((bits >> (16 * i)) & 0xFFFFu);
          m[j + size_t(4 * k + i)] = u >= threshold_ ? 0xFF : 0x00;
        }
      }
    }
  }
  // The same draws as 0 (dropped) or 1 / (1 - p) (kept), n a multiple of 16.
  void fill(float* m, size_t n) {
    uint8_t keep[256];
    for (size_t j = 0; j < n; j += sizeof keep) {
      const size_t c = std::min(sizeof keep, n - j);
      fillKeep(keep, c);
      for (size_t i = 0; i < c; ++i) m[j + i] = keep[i] ? scale_ : 0.0f;
    }
  }
  float scale() const { return scale_; }
  static size_t padded(int64_t n) { return size_t((n + 15) / 16 * 16); }

 private:
  // Generator k's next draw (xorshift128+, shifts 23, 18, 5).
  uint64_t next(int k) {
    uint64_t x = s0_[k];
    const uint64_t y = s1_[k];
    s0_[k] = y;
    x ^= x << 23;
    s1_[k] = x ^ y ^ (x >> 18) ^ (y >> 5);
    return s1_[k] + y;
  }
#ifdef __SSE2__
  // The same for the two generators held in the 64-bit lanes of (x, y).
  static __m128i step(__m128i& x, __m128i& y) {
    __m128i a = x;
    const __m128i b = y;
    x = b;
    a = _mm_xor_si128(a, _mm_slli_epi64(a, 23));
    y = _mm_xor_si128(_mm_xor_si128(a, b), _mm_xor_si128(_mm_srli_epi64(a, 18), _mm_srli_epi64(b, 5)));
    return _mm_add_epi64(y, b);
  }
#endif
  int32_t threshold_;
  float scale_;
  uint64_t s0_[4], s1_[4];
};

// torch::nn::Dropout's values (x * mask / (1 - p) in training, x otherwise) with the mask above.
torch::Tensor dropout(torch::nn::Dropout& d, const torch::Tensor& x) {
  const double p = d->options.p();
  if (!d->is_training() || p <= 0 || x.scalar_type() != torch::kFloat) return d(x);
  auto mask = torch::empty({int64_t(DropoutMask::padded(x.numel()))});
  DropoutMask(p).fill(mask.data_ptr<float>(), size_t(mask.numel()));
  return x * mask.narrow(0, 0, x.numel()).view(x.sizes());
}

// Feature dropout on the image part only (the trailing angle part is kept). The view and
// candidate features are inputs (no gradient), so the dropout is applied in place outside
// autograd: nothing extra is kept for the backward pass.
torch::Tensor dropImage(torch::nn::Dropout& d, torch::Tensor x, int angleSize) {
  const int64_t image = x.size(-1) - angleSize;
  const double p = d->options.p();
  if (image <= 0 || !d->is_training() || p <= 0) return x;
  if (x.requires_grad()) return torch::cat({dropout(d, x.narrow(-1, 0, image)), x.narrow(-1, image, angleSize)}, -1);
  torch::NoGradGuard noGrad;
  if (x.scalar_type() != torch::kFloat || !x.is_contiguous()) {
    auto part = x.narrow(-1, 0, image);
    part.mul_(torch::empty_like(part).bernoulli_(1.0 - p).div_(1.0 - p));
    return x;
  }
  DropoutMask masks(p);
  const int64_t width = x.size(-1);
  const int64_t rows = x.numel() / width;
  std::vector<float> keep(DropoutMask::padded(image));  // one row's mask
  float* data = x.data_ptr<float>();
  for (int64_t r = 0; r < rows; ++r) {
    masks.fill(keep.data(), keep.size());
    float* row = data + r * width;
    for (int64_t k = 0; k < image; ++k) row[k] *= keep[size_t(k)];
  }
  return x;
}

struct LstmDirection {
  torch::Tensor outputs;  // [B, L, H], zeros after each row's length (length-sorted rows)
  torch::Tensor h, c;     // [B, H]: the state after each row's last (forward) or first
                          // (backward) token (length-sorted rows)
};

// One direction of a one-layer LSTM (torch::nn::LSTM's weights and gates i, f, g, o) over a
// packed sequence, as torch's own: at each time step only the rows that have a token there
// (a prefix of the length-sorted batch) run, and rows stay in that order. Unlike torch's, the
// inputs of all steps are one GEMM split once, so the backward pass joins their gradients once
// instead of giving every step a zero-filled gradient of the whole input and adding them up
// (quadratic in the length: a sixth of a 2048-d training iteration).
LstmDirection runLstmDirection(const torch::Tensor& input, const std::vector<int64_t>& batchSizes,
                               const torch::Tensor& wih, const torch::Tensor& whh, const torch::Tensor& bih,
                               const torch::Tensor& bhh, bool reverse) {
  const int64_t T = int64_t(batchSizes.size()), H = whh.size(1), batch = batchSizes.front();
  const auto inputs = torch::linear(input, wih, bih).split_with_sizes(batchSizes, 0);
  std::vector<torch::Tensor> outs(static_cast<size_t>(T)), endedH, endedC;
  torch::Tensor h, c;  // the rows running now
  for (int64_t s = 0; s < T; ++s) {
    const int64_t t = reverse ? T - 1 - s : s;
    const int64_t n = batchSizes[size_t(t)];
    if (!h.defined()) {
      h = torch::zeros({n, H});
      c = torch::zeros({n, H});
    } else if (n < h.size(0)) {  // forward: the rows from n on have ended
      endedH.push_back(h.narrow(0, n, h.size(0) - n));
      endedC.push_back(c.narrow(0, n, c.size(0) - n));
      h = h.narrow(0, 0, n);
      c = c.narrow(0, 0, n);
    } else if (n > h.size(0)) {  // backward: rows start at their last token
      h = torch::cat({h, torch::zeros({n - h.size(0), H})});
      c = torch::cat({c, torch::zeros({n - c.size(0), H})});
    }
    const auto gates = (inputs[size_t(t)] + deferredLinear(h, whh, bhh)).chunk(4, 1);
    c = torch::sigmoid(gates[1]) * c + torch::sigmoid(gates[0]) * torch::tanh(gates[2]);
    h = torch::sigmoid(gates[3]) * torch::tanh(c);
    outs[size_t(t)] = n < batch ? torch::constant_pad_nd(h, {0, 0, 0, batch - n}) : h;
  }
  // Final states in sorted order: the rows still running, then those that ended, latest first.
  endedH.push_back(h);
  endedC.push_back(c);
  std::reverse(endedH.begin(), endedH.end());
  std::reverse(endedC.begin(), endedC.end());
  return {torch::stack(outs, 1), torch::cat(endedH, 0), torch::cat(endedC, 0)};
}
}  // namespace

EncodedInstructions EnvDropModelImpl::encode(const torch::Tensor& tokens, const torch::Tensor& lengths) {
  const int64_t maxLen = lengths.max().item<int64_t>();
  auto t = tokens.narrow(1, 0, maxLen);
  auto emb = dropout(drop, embedding(t));
  namespace rnn = torch::nn::utils::rnn;
  const auto packed = rnn::pack_padded_sequence(emb, lengths, /*batch_first=*/true, /*enforce_sorted=*/false);
  const auto bsTensor = packed.batch_sizes().contiguous();
  const std::vector<int64_t> bs(bsTensor.data_ptr<int64_t>(), bsTensor.data_ptr<int64_t>() + bsTensor.numel());
  auto p = encoderLstm->named_parameters();
  const auto fw = runLstmDirection(packed.data(), bs, p["weight_ih_l0"], p["weight_hh_l0"], p["bias_ih_l0"],
                                   p["bias_hh_l0"], false);
  const auto bw = runLstmDirection(packed.data(), bs, p["weight_ih_l0_reverse"], p["weight_hh_l0_reverse"],
                                   p["bias_ih_l0_reverse"], p["bias_hh_l0_reverse"], true);
  // Padded here, not by pad_packed_sequence: its per-step copies into slices of the output
  // each clone the whole gradient in the backward pass.
  const auto unsort = packed.unsorted_indices();
  const auto ctx = torch::cat({fw.outputs, bw.outputs}, 2).index_select(0, unsort);
  EncodedInstructions e;
  e.h = torch::tanh(encoderToDecoder(torch::cat({fw.h, bw.h}, 1).index_select(0, unsort)));
  e.c = torch::cat({fw.c, bw.c}, 1).index_select(0, unsort);
  e.context = dropout(drop, ctx);
  e.mask = torch::arange(maxLen).unsqueeze(0) >= lengths.unsqueeze(1);
  return e;
}

EncoderBackward::EncoderBackward(const EncodedInstructions& encoded) : encoder_(encoded), decoder_(encoded) {
  if (!torch::GradMode::is_enabled() || !encoded.context.requires_grad()) return;
  split_ = true;
  decoder_.context = encoded.context.detach();
  decoder_.h = encoded.h.detach().requires_grad_();
  decoder_.c = encoded.c.detach().requires_grad_();
  decoder_.contextGradient = ContextGradient::create();
  decoder_.contextRows = torch::arange(encoded.context.size(0), torch::kInt64);
}

void EncoderBackward::run() {
  if (!split_) return;
  std::vector<torch::Tensor> outputs, grads;
  const auto& ctx = encoder_.context;
  auto gc = decoder_.contextGradient->take(ctx.size(0), ctx.size(1), ctx.size(2));
  if (gc.defined()) {
    outputs.push_back(ctx);
    grads.push_back(gc);
  }
  for (const auto& [enc, dec] : {std::pair{encoder_.h, decoder_.h}, {encoder_.c, decoder_.c}}) {
    if (dec.grad().defined() && enc.requires_grad()) {
      outputs.push_back(enc);
      grads.push_back(dec.grad());
    }
  }
  if (!outputs.empty()) torch::autograd::backward(outputs, grads);
}


std::pair<DecoderState, torch::Tensor> EnvDropModelImpl::step(const torch::Tensor& action, torch::Tensor views,
                                                             torch::Tensor candidates,
                                                             const torch::Tensor& candidateMask,
                                                             const DecoderState& state,
                                                             const EncodedInstructions& enc) {
  auto a = dropout(drop, actionEmbed->forward(action));
  views = dropImage(featureDrop, views, config_.angleSize);
  auto prev = dropout(drop, state.hTilde);
  auto [attended, unused] = featureAttention->attend(prev, views);
  const DecoderState next = decode(a, attended, state, enc);
  candidates = dropImage(featureDrop, candidates, config_.angleSize);
  auto [u, logits] = candidateAttention->attend(dropout(drop, next.hTilde), candidates, candidateMask);
  return {next, logits};
}

c10::intrusive_ptr<GatheredContext> EnvDropModelImpl::withFeatureDropout(const GatheredContext& c, int64_t B,
                                                                         int64_t N, const char* what) {
  const int64_t D = config_.featureSize, A = config_.angleSize;
  if (c.B != B || (N >= 0 && c.N != N) || c.D != D || c.A != A) {
    throw InvalidArgument(std::string("EnvDropModel::step: expected ") + what + " [" + std::to_string(B) + ", " +
                          (N >= 0 ? std::to_string(N) : std::string("K")) + "] of " + std::to_string(D) + " + " +
                          std::to_string(A) + " features, got [" + std::to_string(c.B) + ", " + std::to_string(c.N) +
                          "] of " + std::to_string(c.D) + " + " + std::to_string(c.A));
  }
  auto out = c10::make_intrusive<GatheredContext>(c);
  out->keep = torch::Tensor();
  out->scale = 1.0f;
  const double p = featureDrop->options.p();
  if (D > 0 && featureDrop->is_training() && p > 0) {
    // dropImage's draws over the same features as a tensor [B, N, D + A] (the same mask when D
    // is a multiple of 16).
    DropoutMask masks(p);
    out->keep = torch::empty({int64_t(DropoutMask::padded(B * c.N * D))}, torch::kUInt8);
    masks.fillKeep(out->keep.data_ptr<uint8_t>(), size_t(out->keep.numel()));
    out->scale = masks.scale();
  }
  return out;
}

std::pair<DecoderState, torch::Tensor> EnvDropModelImpl::step(const torch::Tensor& action, const GatheredContext& views,
                                                             const GatheredContext& candidates,
                                                             const torch::Tensor& candidateMask,
                                                             const DecoderState& state,
                                                             const EncodedInstructions& enc) {
  const int64_t B = action.size(0);
  auto a = dropout(drop, actionEmbed->forward(action));
  const auto v = withFeatureDropout(views, B, 36, "views");
  auto prev = dropout(drop, state.hTilde);
  auto [attended, unused] = featureAttention->attendGathered(prev, v);
  const DecoderState next = decode(a, attended, state, enc);
  const auto c = withFeatureDropout(candidates, B, -1, "candidates");
  auto [u, logits] = candidateAttention->attendGathered(dropout(drop, next.hTilde), c, candidateMask);
  return {next, logits};
}

DecoderState EnvDropModelImpl::decode(const torch::Tensor& a, const torch::Tensor& attended, const DecoderState& state,
                                      const EncodedInstructions& enc) {
  // torch's LSTMCell written out (the same values), its weights' gradients formed once per
  // backward pass (deferred_linear.h).
  auto& lstm = *decoderLstm;
  const auto gates = deferredLinear(state.hTilde, lstm.weight_hh, lstm.bias_hh) +
                     deferredLinear(torch::cat({a, attended}, 1), lstm.weight_ih, lstm.bias_ih);
  const auto g = gates.chunk(4, 1);
  DecoderState next;
  next.c = torch::sigmoid(g[1]) * state.c + torch::sigmoid(g[0]) * torch::tanh(g[2]);
  next.h = torch::sigmoid(g[3]) * torch::tanh(next.c);
  auto [hTilde, w] =
      instructionAttention->tilde(dropout(drop, next.h), enc.context, enc.mask, enc.contextGradient, enc.contextRows);
  next.hTilde = hTilde;
  return next;
}

torch::Tensor EnvDropModelImpl::value(const DecoderState& state) { return critic->forward(state.h).squeeze(1); }

int64_t parameterCount(torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

}  // namespace justask::agent
