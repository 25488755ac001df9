#pragma once
// The arithmetic of a NetSpec in libtorch, shared by TorchNet (inference) and NetModule
// (training). Not a public header.

#include <torch/torch.h>

#include <vector>

#include "justask/agent/cnn.h"

namespace justask::agent {

/// Runs the nodes of `spec` (geometry only; conv weights / biases per node in `weight` /
/// `bias`, undefined for other ops) on `x` [N, C, H, W]; returns [N, D].
torch::Tensor runNetSpec(const NetSpec& spec, const std::vector<torch::Tensor>& weight,
                         const std::vector<torch::Tensor>& bias, const torch::Tensor& x);

}  // namespace justask::agent
