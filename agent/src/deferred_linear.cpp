#include "justask/agent/deferred_linear.h"

#include <mutex>
#include <vector>

#include <torch/csrc/autograd/engine.h>

namespace justask::agent {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// The inputs and output gradients of one weight's steps, awaiting the end of the backward pass.
struct Pending {
  torch::Tensor weight;
  std::vector<torch::Tensor> inputs, grads;
};

std::mutex pendingMutex;
std::vector<Pending> pending;  // guarded by pendingMutex

// Adds sum_t G_t^T X_t to each pending weight's .grad (runs once, at the end of the backward pass).
void flushPending() {
  std::vector<Pending> work;
  {
    std::lock_guard<std::mutex> lock(pendingMutex);
    work.swap(pending);
  }
  torch::NoGradGuard noGrad;
  for (auto& p : work) {
    const auto x = p.inputs.size() == 1 ? p.inputs[0] : torch::cat(p.inputs, 0);
    const auto g = p.grads.size() == 1 ? p.grads[0] : torch::cat(p.grads, 0);
    auto& grad = p.weight.mutable_grad();
    if (grad.defined()) {
      grad.addmm_(g.t(), x);
    } else {
      grad = g.t().mm(x);
    }
  }
}

void defer(const torch::Tensor& weight, const torch::Tensor& x, const torch::Tensor& g) {
  std::lock_guard<std::mutex> lock(pendingMutex);
  Pending* slot = nullptr;
  for (auto& p : pending) {
    if (p.weight.unsafeGetTensorImpl() == weight.unsafeGetTensorImpl()) slot = &p;
  }
  if (slot == nullptr) {
    pending.push_back({weight, {}, {}});
    slot = &pending.back();
  }
  slot->inputs.push_back(x);
  slot->grads.push_back(g.contiguous());
  // Every deferral queues the flush on the running backward pass: the first to run flushes all
  // of the pass (the rest find nothing), and a pass that failed midway cannot stop a later one
  // from flushing.
  torch::autograd::Engine::get_default_engine().queue_callback(flushPending);
}

// Backward of y = x W^T (+ b): the input's (and bias's) gradient now, the weight's deferred.
variable_list linearBackward(AutogradContext* ctx, const torch::Tensor& g, bool bias) {
  const auto saved = ctx->get_saved_variables();
  const auto& x = saved[0];
  const auto& weight = saved[1];
  torch::Tensor gx, gb;
  if (ctx->needs_input_grad(0)) gx = g.mm(weight);
  if (ctx->needs_input_grad(1)) defer(weight, x, g);
  if (!bias) return {gx, torch::Tensor()};
  if (ctx->needs_input_grad(2)) gb = g.sum(0);
  return {gx, torch::Tensor(), gb};
}

// Two functions: an autograd function takes no undefined tensor input.
struct DeferredLinearBias : torch::autograd::Function<DeferredLinearBias> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias) {
    ctx->save_for_backward({x, weight});
    return torch::linear(x, weight, bias);
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) { return linearBackward(ctx, grads[0], true); }
};

struct DeferredLinearNoBias : torch::autograd::Function<DeferredLinearNoBias> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight) {
    ctx->save_for_backward({x, weight});
    return torch::linear(x, weight);
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) { return linearBackward(ctx, grads[0], false); }
};

}  // namespace

torch::Tensor deferredLinear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  if (!torch::GradMode::is_enabled() || !weight.requires_grad() || !weight.is_leaf() || x.dim() != 2) {
    return torch::linear(x, weight, bias);
  }
  return bias.defined() ? DeferredLinearBias::apply(x, weight, bias) : DeferredLinearNoBias::apply(x, weight);
}

}  // namespace justask::agent
