#pragma once
// y = x W^T (+ b) whose weight gradient is formed once per backward pass.
//
// A decoder step multiplies a small batch (at most 64 rows) by large weights (the LSTM's input
// weight is 2048 x 2240 at EnvDrop's sizes). Through torch::linear, autograd forms the weight
// gradient of every step as a new matrix and adds it to .grad: passes over the whole weight per
// step, a tenth of a 2048-d training iteration. Here the backward pass keeps each step's input
// and output gradient, and one callback at its end adds G^T X over all steps (one large GEMM).
// The forward values are torch::linear's; the weight gradient differs only in the order of its
// float sums.

#include <torch/torch.h>

namespace justask::agent {

/// torch::linear(x, weight, bias) for 2-D x (bias may be undefined). Outside grad mode, or
/// when `weight` is not a leaf that needs a gradient, it is torch::linear itself.
torch::Tensor deferredLinear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias = {});

}  // namespace justask::agent
