#include "justask/agent/fixed_context_attention.h"

#include "justask/core/error.h"

#include <ATen/Parallel.h>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace justask::agent {

namespace {
std::mutex registryMutex;
std::unordered_map<int64_t, std::weak_ptr<ContextGradient>> registry;  // guarded by registryMutex
int64_t nextId = 1;                                                     // guarded by registryMutex
}  // namespace

std::shared_ptr<ContextGradient> ContextGradient::create() {
  std::lock_guard<std::mutex> lock(registryMutex);
  std::shared_ptr<ContextGradient> c(new ContextGradient(nextId++));
  registry[c->id_] = c;
  return c;
}

ContextGradient::~ContextGradient() {
  std::lock_guard<std::mutex> lock(registryMutex);
  registry.erase(id_);
}

std::shared_ptr<ContextGradient> ContextGradient::find(int64_t id) {
  std::lock_guard<std::mutex> lock(registryMutex);
  const auto it = registry.find(id);
  return it == registry.end() ? nullptr : it->second.lock();
}

void ContextGradient::record(torch::Tensor rows, torch::Tensor weights, torch::Tensor gradAttended,
                             torch::Tensor gradLogits, torch::Tensor target) {
  std::lock_guard<std::mutex> lock(mutex_);
  parts_.push_back({std::move(rows), std::move(weights), std::move(gradAttended), std::move(gradLogits),
                    std::move(target)});
}

torch::Tensor ContextGradient::take(int64_t B, int64_t L, int64_t C) {
  std::vector<Part> parts;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    parts.swap(parts_);
  }
  if (parts.empty()) return {};
  torch::NoGradGuard noGrad;
  // Stack every step's rows: left [S, L] against right [S, C], the weights with the attended
  // vector's gradient and the logits' gradients with the target; then per batch row b,
  // grad[b] = left_b^T right_b over the stacked rows that belong to b.
  std::vector<torch::Tensor> left, right, rows;
  for (const auto& p : parts) {
    if (p.gradAttended.defined()) {
      left.push_back(p.weights);
      right.push_back(p.gradAttended);
      rows.push_back(p.rows);
    }
    left.push_back(p.gradLogits);
    right.push_back(p.target);
    rows.push_back(p.rows);
  }
  const auto l = torch::cat(left, 0), r = torch::cat(right, 0);
  const auto allRows = torch::cat(rows, 0).contiguous();
  if (l.size(1) != L || r.size(1) != C) {
    throw InvalidArgument("ContextGradient: recorded parts do not match the context's shape");
  }
  std::vector<std::vector<int64_t>> byRow(static_cast<size_t>(B));
  const int64_t* rp = allRows.data_ptr<int64_t>();
  for (int64_t i = 0; i < allRows.numel(); ++i) {
    if (rp[i] < 0 || rp[i] >= B) throw InvalidArgument("ContextGradient: a recorded row is outside the batch");
    byRow[size_t(rp[i])].push_back(i);
  }
  auto grad = torch::zeros({B, L, C});
  for (int64_t b = 0; b < B; ++b) {
    if (byRow[size_t(b)].empty()) continue;
    const auto idx = torch::tensor(byRow[size_t(b)], torch::kInt64);
    grad[b].addmm_(l.index_select(0, idx).t(), r.index_select(0, idx));
  }
  return grad;
}

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// Eight partial sums, so that the compiler vectorises the loop without reassociating floats.
float dot(const float* a, const float* b, int64_t n) {
  float s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    for (int j = 0; j < 8; ++j) s[j] += a[i + j] * b[i + j];
  }
  float t = ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]));
  for (; i < n; ++i) t += a[i] * b[i];
  return t;
}

void axpy(float a, const float* x, float* y, int64_t n) {
  for (int64_t i = 0; i < n; ++i) y[i] += a * x[i];
}

// dot and axpy with the dropout's byte mask on x (0x00 dropped, 0xFF kept). SSE2 (every
// x86-64) ANDs x with the mask widened to 32 bits, 16 elements at a time; the compiler's own
// vectorisation of a byte-to-float conversion was slower than copying the features.
#ifdef __SSE2__
inline void widen(__m128i m, __m128 out[4]) {
  const __m128i lo = _mm_unpacklo_epi8(m, m), hi = _mm_unpackhi_epi8(m, m);
  out[0] = _mm_castsi128_ps(_mm_unpacklo_epi16(lo, lo));
  out[1] = _mm_castsi128_ps(_mm_unpackhi_epi16(lo, lo));
  out[2] = _mm_castsi128_ps(_mm_unpacklo_epi16(hi, hi));
  out[3] = _mm_castsi128_ps(_mm_unpackhi_epi16(hi, hi));
}
#endif

float maskedDot(const float* x, const uint8_t* keep, const float* b, int64_t n) {
  int64_t i = 0;
  float t = 0;
#ifdef __SSE2__
  __m128 s[4] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
  for (; i + 16 <= n; i += 16) {
    __m128 m[4];
    widen(_mm_loadu_si128(reinterpret_cast<const __m128i*>(keep + i)), m);
    for (int k = 0; k < 4; ++k) {
      const __m128 xv = _mm_and_ps(_mm_loadu_ps(x + i + 4 * k), m[k]);
      s[k] = _mm_add_ps(s[k], _mm_mul_ps(xv, _mm_loadu_ps(b + i + 4 * k)));
    }
  }
  alignas(16) float lanes[4];
  _mm_store_ps(lanes, _mm_add_ps(_mm_add_ps(s[0], s[1]), _mm_add_ps(s[2], s[3])));
  t = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
#endif
  for (; i < n; ++i) t += (keep[i] ? x[i] : 0.0f) * b[i];
  return t;
}

void maskedAxpy(float a, const float* x, const uint8_t* keep, float* y, int64_t n) {
  int64_t i = 0;
#ifdef __SSE2__
  const __m128 av = _mm_set1_ps(a);
  for (; i + 16 <= n; i += 16) {
    __m128 m[4];
    widen(_mm_loadu_si128(reinterpret_cast<const __m128i*>(keep + i)), m);
    for (int k = 0; k < 4; ++k) {
      const __m128 xv = _mm_and_ps(_mm_loadu_ps(x + i + 4 * k), m[k]);
      _mm_storeu_ps(y + i + 4 * k, _mm_add_ps(_mm_loadu_ps(y + i + 4 * k), _mm_mul_ps(av, xv)));
    }
  }
#endif
  for (; i < n; ++i) y[i] += keep[i] ? a * x[i] : 0.0f;
}

// The N entries of one batch row of a dense context: C contiguous floats each.
struct DenseEntries {
  const float* row;
  int64_t C;
  float dot(int64_t n, const float* t) const { return agent::dot(row + n * C, t, C); }
  void axpy(int64_t n, float w, float* y) const { agent::axpy(w, row + n * C, y, C); }
};

// The N entries of one batch row of a GatheredContext.
struct GatheredEntries {
  const float* const* images;
  const float* const* angles;
  const uint8_t* keep;  // this row's mask, or null
  int64_t D, A;
  float scale;
  float dot(int64_t n, const float* t) const {
    float s = 0;
    if (images[n] != nullptr) {
      s = keep != nullptr ? scale * maskedDot(images[n], keep + n * D, t, D) : agent::dot(images[n], t, D);
    }
    if (angles[n] != nullptr) s += agent::dot(angles[n], t + D, A);
    return s;
  }
  void axpy(int64_t n, float w, float* y) const {
    if (images[n] != nullptr) {
      if (keep != nullptr) maskedAxpy(w * scale, images[n], keep + n * D, y, D);
      else agent::axpy(w, images[n], y, D);
    }
    if (angles[n] != nullptr) agent::axpy(w, angles[n], y + D, A);
  }
};

struct Shape {
  int64_t B, N, C;
};

// One batch row: logits, softmax weights and the attended vector.
template <class Entries>
void forwardRow(const Entries& context, const float* target, const bool* mask, const Shape& s, float* logits,
                float* weights, float* attended) {
  float top = -std::numeric_limits<float>::infinity();
  for (int64_t n = 0; n < s.N; ++n) {
    const float l = mask != nullptr && mask[n] ? -std::numeric_limits<float>::infinity() : context.dot(n, target);
    logits[n] = l;
    if (l > top) top = l;
  }
  // As torch's softmax: a row masked everywhere gives NaN weights.
  float sum = 0;
  for (int64_t n = 0; n < s.N; ++n) {
    weights[n] = std::exp(logits[n] - top);
    sum += weights[n];
  }
  for (int64_t n = 0; n < s.N; ++n) weights[n] /= sum;
  std::fill(attended, attended + s.C, 0.0f);
  for (int64_t n = 0; n < s.N; ++n) {
    if (weights[n] != 0.0f) context.axpy(n, weights[n], attended);
  }
}

// One batch row of the backward pass: the target's gradient from those of attended and logits
// (either may be absent).
template <class Entries>
void backwardRow(const Entries& context, const float* weights, const bool* mask, const float* gradAttended,
                 const float* gradLogits, const Shape& s, float* g, float* gradTarget) {
  for (int64_t n = 0; n < s.N; ++n) g[n] = 0;
  if (gradAttended != nullptr) {
    // d logits_n = w_n (d w_n - sum_m w_m d w_m), d w_n = context_n . d attended.
    float mean = 0;
    for (int64_t n = 0; n < s.N; ++n) {
      if (weights[n] != 0.0f) {
        g[n] = context.dot(n, gradAttended);
        mean += weights[n] * g[n];
      }
    }
    for (int64_t n = 0; n < s.N; ++n) g[n] = weights[n] * (g[n] - mean);
  }
  if (gradLogits != nullptr) {
    for (int64_t n = 0; n < s.N; ++n) {
      if (mask == nullptr || !mask[n]) g[n] += gradLogits[n];
    }
  }
  std::fill(gradTarget, gradTarget + s.C, 0.0f);
  for (int64_t n = 0; n < s.N; ++n) {
    if (g[n] != 0.0f) context.axpy(n, g[n], gradTarget);
  }
}

Shape shapeOf(const torch::Tensor& context) { return {context.size(0), context.size(1), context.size(2)}; }

// The mask travels as a bool tensor; an empty one means "no mask" (an autograd function takes
// no undefined tensor input).
const bool* maskRow(const torch::Tensor& mask, int64_t b, int64_t N) {
  return mask.numel() == 0 ? nullptr : mask.data_ptr<bool>() + b * N;
}

// Every batch row's forward pass: {attended [B, C], logits [B, N], weights [B, N]};
// `entries(b)` gives row b's entries.
template <class EntriesOf>
std::array<torch::Tensor, 3> forwardRows(const EntriesOf& entries, const torch::Tensor& target,
                                         const torch::Tensor& mask, const Shape& s) {
  const auto q = target.contiguous();
  std::array<torch::Tensor, 3> out = {torch::empty({s.B, s.C}), torch::empty({s.B, s.N}), torch::empty({s.B, s.N})};
  const float* qp = q.data_ptr<float>();
  float* ap = out[0].data_ptr<float>();
  float* lp = out[1].data_ptr<float>();
  float* wp = out[2].data_ptr<float>();
  at::parallel_for(0, s.B, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      forwardRow(entries(b), qp + b * s.C, maskRow(mask, b, s.N), s, lp + b * s.N, wp + b * s.N, ap + b * s.C);
    }
  });
  return out;
}

// Every batch row's backward pass: the target's gradient [B, C] from those of attended (ga)
// and logits (gl), either undefined; the logits' whole gradient into gradLogits [B, N].
template <class EntriesOf>
torch::Tensor backwardRows(const EntriesOf& entries, const torch::Tensor& weights, const torch::Tensor& mask,
                           const torch::Tensor& ga, const torch::Tensor& gl, const Shape& s, torch::Tensor& gradLogits) {
  auto gradTarget = torch::empty({s.B, s.C});
  gradLogits = torch::empty({s.B, s.N});
  const float* wp = weights.data_ptr<float>();
  const float* gap = ga.defined() ? ga.data_ptr<float>() : nullptr;
  const float* glp = gl.defined() ? gl.data_ptr<float>() : nullptr;
  float* gp = gradTarget.data_ptr<float>();
  float* g = gradLogits.data_ptr<float>();
  at::parallel_for(0, s.B, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      backwardRow(entries(b), wp + b * s.N, maskRow(mask, b, s.N), gap ? gap + b * s.C : nullptr,
                  glp ? glp + b * s.N : nullptr, s, g + b * s.N, gp + b * s.C);
    }
  });
  return gradTarget;
}

struct FixedContextAttention : torch::autograd::Function<FixedContextAttention> {
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& target, const torch::Tensor& context,
                               const torch::Tensor& mask, int64_t collectId, const torch::Tensor& rows) {
    const Shape s = shapeOf(context);
    const float* cp = context.data_ptr<float>();
    auto [attended, logits, weights] =
        forwardRows([&](int64_t b) { return DenseEntries{cp + b * s.N * s.C, s.C}; }, target, mask, s);
    ctx->set_materialize_grads(false);
    ctx->saved_data["collect"] = collectId;
    ctx->save_for_backward({context, weights, mask, collectId != 0 ? target.contiguous() : torch::Tensor(), rows});
    return {attended, logits};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto& context = saved[0];
    const auto& weights = saved[1];
    const auto& mask = saved[2];
    const int64_t collectId = ctx->saved_data["collect"].toInt();
    const Shape s = shapeOf(context);
    const auto ga = grads[0].defined() ? grads[0].contiguous() : torch::Tensor();
    const auto gl = grads[1].defined() ? grads[1].contiguous() : torch::Tensor();
    const variable_list none = {torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor()};
    if (!ga.defined() && !gl.defined()) return none;
    std::shared_ptr<ContextGradient> collect;
    if (collectId != 0) {
      collect = ContextGradient::find(collectId);
      if (!collect) throw Error("attendFixedContext: the context's gradient collector is gone before the backward pass");
    }
    const float* cp = context.data_ptr<float>();
    torch::Tensor gradLogits;  // the logits' whole gradient, for the collector
    auto gradTarget = backwardRows([&](int64_t b) { return DenseEntries{cp + b * s.N * s.C, s.C}; }, weights, mask,
                                   ga, gl, s, gradLogits);
    if (collect) collect->record(saved[4], weights, ga, gradLogits, saved[3]);
    variable_list out = none;
    out[0] = gradTarget;
    return out;
  }
};

GatheredEntries entriesOf(const GatheredContext& c, int64_t b) {
  return {c.images.data() + b * c.N, c.angles.data() + b * c.N,
          c.keep.defined() ? c.keep.data_ptr<uint8_t>() + b * c.N * c.D : nullptr, c.D, c.A, c.scale};
}

c10::intrusive_ptr<GatheredContext> savedContext(AutogradContext* ctx) {
  return c10::static_intrusive_pointer_cast<GatheredContext>(ctx->saved_data["context"].toCapsule());
}

struct GatheredContextAttention : torch::autograd::Function<GatheredContextAttention> {
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& target,
                               const c10::intrusive_ptr<GatheredContext>& context, const torch::Tensor& mask) {
    const GatheredContext& c = *context;
    const Shape s{c.B, c.N, c.D + c.A};
    auto [attended, logits, weights] = forwardRows([&](int64_t b) { return entriesOf(c, b); }, target, mask, s);
    ctx->set_materialize_grads(false);
    ctx->saved_data["context"] = c10::IValue::make_capsule(context);
    ctx->save_for_backward({weights, mask});
    return {attended, logits};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto& weights = saved[0];
    const auto& mask = saved[1];
    const auto context = savedContext(ctx);
    const GatheredContext& c = *context;
    const Shape s{c.B, c.N, c.D + c.A};
    const auto ga = grads[0].defined() ? grads[0].contiguous() : torch::Tensor();
    const auto gl = grads[1].defined() ? grads[1].contiguous() : torch::Tensor();
    variable_list out = {torch::Tensor(), torch::Tensor(), torch::Tensor()};
    if (!ga.defined() && !gl.defined()) return out;
    torch::Tensor gradLogits;
    const auto gradTarget = backwardRows([&](int64_t b) { return entriesOf(c, b); }, weights, mask, ga, gl, s, gradLogits);
    out[0] = gradTarget;
    return out;
  }
};

std::string shapeString(const torch::Tensor& t) {
  std::string out = "[";
  for (int64_t d = 0; d < t.dim(); ++d) out += (d ? ", " : "") + std::to_string(t.size(d));
  return out + "]";
}

}  // namespace

std::pair<torch::Tensor, torch::Tensor> attendFixedContext(const torch::Tensor& target, const torch::Tensor& context,
                                                           const torch::Tensor& mask,
                                                           const std::shared_ptr<ContextGradient>& collect,
                                                           const torch::Tensor& rows) {
  if (target.dim() != 2 || context.dim() != 3 || context.size(0) != target.size(0) ||
      context.size(2) != target.size(1)) {
    throw InvalidArgument("attendFixedContext: expected target [B, C] and context [B, N, C], got " +
                          shapeString(target) + " and " + shapeString(context));
  }
  if (target.scalar_type() != torch::kFloat || context.scalar_type() != torch::kFloat) {
    throw InvalidArgument("attendFixedContext: expected float tensors");
  }
  if (context.requires_grad()) throw InvalidArgument("attendFixedContext: the context must not need a gradient");
  if (mask.defined() && (mask.scalar_type() != torch::kBool || mask.dim() != 2 || mask.size(0) != context.size(0) ||
                         mask.size(1) != context.size(1))) {
    throw InvalidArgument("attendFixedContext: expected a bool mask [B, N], got " + shapeString(mask));
  }
  if (collect && (!rows.defined() || rows.scalar_type() != torch::kInt64 || rows.dim() != 1 ||
                  rows.size(0) != context.size(0))) {
    throw InvalidArgument("attendFixedContext: a collector needs rows [B] (int64), got " +
                          (rows.defined() ? shapeString(rows) : std::string("none")));
  }
  const auto m = mask.defined() ? mask.contiguous() : torch::empty({0}, torch::kBool);
  const bool collecting = collect && torch::GradMode::is_enabled();
  if (collecting && !target.requires_grad()) {
    // No backward node would run, and the context's gradient would be lost without a word.
    throw InvalidArgument("attendFixedContext: a collector needs a target that takes a gradient");
  }
  auto out = FixedContextAttention::apply(target, context.contiguous(), m, collecting ? collect->id() : int64_t(0),
                                          collecting ? rows.contiguous() : torch::empty({0}, torch::kInt64));
  return {out[0], out[1]};
}

torch::Tensor GatheredContext::dense() const {
  auto out = torch::zeros({B, N, D + A});
  float* op = out.data_ptr<float>();
  const uint8_t* kp = keep.defined() ? keep.data_ptr<uint8_t>() : nullptr;
  for (int64_t e = 0; e < B * N; ++e) {
    float* row = op + e * (D + A);
    if (images[size_t(e)] != nullptr) {
      for (int64_t k = 0; k < D; ++k) {
        row[k] = kp == nullptr ? images[size_t(e)][k] : kp[e * D + k] ? images[size_t(e)][k] * scale : 0.0f;
      }
    }
    if (angles[size_t(e)] != nullptr) std::copy(angles[size_t(e)], angles[size_t(e)] + A, row + D);
  }
  return out;
}

std::pair<torch::Tensor, torch::Tensor> attendGatheredContext(const torch::Tensor& target,
                                                              const c10::intrusive_ptr<GatheredContext>& context,
                                                              const torch::Tensor& mask) {
  if (!context) throw InvalidArgument("attendGatheredContext: no context");
  const GatheredContext& c = *context;
  if (target.dim() != 2 || target.size(0) != c.B || target.size(1) != c.D + c.A) {
    throw InvalidArgument("attendGatheredContext: expected target [" + std::to_string(c.B) + ", " +
                          std::to_string(c.D + c.A) + "], got " + shapeString(target));
  }
  if (target.scalar_type() != torch::kFloat) throw InvalidArgument("attendGatheredContext: expected a float target");
  if (int64_t(c.images.size()) != c.B * c.N || int64_t(c.angles.size()) != c.B * c.N) {
    throw InvalidArgument("attendGatheredContext: expected " + std::to_string(c.B * c.N) +
                          " image and angle pointers, got " + std::to_string(c.images.size()) + " and " +
                          std::to_string(c.angles.size()));
  }
  if (c.keep.defined() && (c.keep.scalar_type() != torch::kUInt8 || !c.keep.is_contiguous() ||
                           c.keep.numel() < c.B * c.N * c.D)) {
    throw InvalidArgument("attendGatheredContext: expected a contiguous uint8 keep mask of at least " +
                          std::to_string(c.B * c.N * c.D) + " entries, got " + shapeString(c.keep));
  }
  if (mask.defined() && (mask.scalar_type() != torch::kBool || mask.dim() != 2 || mask.size(0) != c.B ||
                         mask.size(1) != c.N)) {
    throw InvalidArgument("attendGatheredContext: expected a bool mask [B, N], got " + shapeString(mask));
  }
  const auto m = mask.defined() ? mask.contiguous() : torch::empty({0}, torch::kBool);
  auto out = GatheredContextAttention::apply(target, context, m);
  return {out[0], out[1]};
}

}  // namespace justask::agent
