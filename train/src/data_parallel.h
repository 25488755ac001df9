#pragma once
// Data-parallel training under mpirun (docs/SCALING.md): the gradients of every rank's slice of
// a batch combined over the ranks, and rank 0's weights on every rank. One process: nothing.

#include <string>
#include <vector>

#include <torch/torch.h>

#include "justask/agent/nav_env.h"

namespace justask::train {

/// After backward, before clipping: every parameter's gradient summed over the ranks (one
/// allreduce of all of them) and multiplied by `scale` (1 / ranks for the mean of the ranks'
/// means; 1 when each rank's loss is already its share of the whole batch's). A parameter
/// without a gradient on a rank counts as zeros there.
void reduceGradients(torch::optim::Optimizer& optim, double scale);

/// InvalidArgument "<job>: a batch of B cannot be split over N ranks ..." unless `batch` is a
/// multiple of the ranks (each rank's loss is its rows' mean: the shares must be equal).
void requireBatchSplits(const std::string& job, int batch);

/// This rank's equal share of a batch drawn the same on every rank (the whole batch for one
/// process).
std::vector<const agent::EnvEpisode*> rankRows(const std::vector<const agent::EnvEpisode*>& batch);

/// Rank 0's parameters and buffers of `m` on every rank (a fresh model or one restored from a
/// checkpoint: every rank starts from the same weights).
void broadcastModule(torch::nn::Module& m);

}  // namespace justask::train
