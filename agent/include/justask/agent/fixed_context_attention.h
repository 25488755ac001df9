#pragma once
// Soft dot attention over a context that takes no gradient (the view and candidate features).
//
// EnvDrop's SoftDotAttention is two batched matrix-vector products over the context (logits
// = context . target, attended = weights . context) and two more in the backward pass. Through
// torch::bmm each of them is a separate OpenBLAS GEMM per batch row, which packs that row's
// context (36 views x 2,176 floats at 2048-d) before a one-column product: at 2048-d the view
// attention cost more than the decoder's LSTM input GEMM (11.4 against 9.8 ms a step of 64).
// Here one pass per batch row computes the logits, the softmax and the attended vector while
// the row's context is in cache, and the backward pass does the same for the target's
// gradient. The values are those of the torch form up to the order of float sums.

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace justask::agent {

/// The gradient of a context that many decoder steps attend to (the instructions' encoding),
/// formed once. Through autograd every step would hand the whole context [B, L, C] a new dense
/// gradient, added to the others one by one (and scattered back through every compaction of the
/// batch): a fifth of a blind training iteration. Instead each step's backward records its
/// rank-two part per batch row (attention weights x gradient of the attended vector, logit
/// gradients x target) and gradient() sums them with one small GEMM per batch row.
class ContextGradient {
 public:
  static std::shared_ptr<ContextGradient> create();
  ~ContextGradient();
  ContextGradient(const ContextGradient&) = delete;
  ContextGradient& operator=(const ContextGradient&) = delete;

  /// The collector `create` returned under this id, or null once it is gone.
  static std::shared_ptr<ContextGradient> find(int64_t id);
  int64_t id() const { return id_; }

  /// One step's part: rows [R] (int64, batch rows of the full context), weights and logit
  /// gradients [R, L], gradient of the attended vector (may be undefined) and target [R, C].
  void record(torch::Tensor rows, torch::Tensor weights, torch::Tensor gradAttended, torch::Tensor gradLogits,
              torch::Tensor target);
  /// The sum of the recorded parts as the gradient of the full context [B, L, C]; undefined when
  /// nothing was recorded. Clears the records.
  torch::Tensor take(int64_t B, int64_t L, int64_t C);

 private:
  explicit ContextGradient(int64_t id) : id_(id) {}
  struct Part {
    torch::Tensor rows, weights, gradAttended, gradLogits, target;
  };
  int64_t id_;
  std::mutex mutex_;
  std::vector<Part> parts_;
};

/// For target [B, C], context [B, N, C] (float, no gradient) and mask [B, N] (bool, true =
/// masked, or undefined): logits = context . target with masked entries -inf, weights =
/// softmax(logits), attended = sum_n weights_n context_n. Returns {attended [B, C], logits
/// [B, N]}; the gradient reaches `target` only. Throws InvalidArgument on other shapes or types.
/// With `collect` (and `rows` [B] int64: the row of the collector's full context that each
/// row of `context` is), the backward pass also adds the context's gradient to `collect`.
std::pair<torch::Tensor, torch::Tensor> attendFixedContext(const torch::Tensor& target, const torch::Tensor& context,
                                                           const torch::Tensor& mask,
                                                           const std::shared_ptr<ContextGradient>& collect = nullptr,
                                                           const torch::Tensor& rows = {});

/// A context read where it lies instead of copied into one tensor: entry n of batch row b is
/// [image (D floats), angle (A floats)] with image = images[b * N + n] and angle =
/// angles[b * N + n] (null: zeros). With `keep` (dropout), image element k is multiplied by
/// `scale` where keep[(b * N + n) * D + k] is 0xFF and by 0 where it is 0x00 (no other
/// values). For the 36 views of a decoder step this saves copying [B, 36, D + A] floats out of
/// the feature store, the feature dropout's pass over them, and keeping the copy for the
/// backward pass (the byte mask is a quarter of its size).
/// The pointers must stay valid until the backward pass (`owners` may hold what they point
/// into).
struct GatheredContext : torch::CustomClassHolder {
  int64_t B = 0, N = 0, D = 0, A = 0;
  std::vector<const float*> images, angles;  ///< [B * N] each
  torch::Tensor keep;                        ///< [>= B * N * D] uint8 0x00 / 0xFF, or undefined: no dropout
  float scale = 1.0f;
  std::vector<torch::Tensor> owners;
  /// The same context as one tensor [B, N, D + A] (dropout applied).
  torch::Tensor dense() const;
};

/// attendFixedContext over a gathered context (no gradient reaches it): the same values and
/// target gradient as attendFixedContext(target, context->dense(), mask). Throws
/// InvalidArgument when the shapes disagree or a pointer table has the wrong size.
std::pair<torch::Tensor, torch::Tensor> attendGatheredContext(const torch::Tensor& target,
                                                              const c10::intrusive_ptr<GatheredContext>& context,
                                                              const torch::Tensor& mask = {});

}  // namespace justask::agent
