#include "data_parallel.h"

#include <cstring>
#include <vector>

#include "justask/core/error.h"
#include "justask/core/ranks.h"

namespace justask::train {

void reduceGradients(torch::optim::Optimizer& optim, double scale) {
  if (ranks().size == 1) return;
  std::vector<torch::Tensor> params;
  size_t total = 0;
  for (auto& g : optim.param_groups())
    for (auto& p : g.params()) {
      params.push_back(p);
      total += size_t(p.numel());
    }
  std::vector<float> flat(total, 0.0f);
  size_t at = 0;
  for (auto& p : params) {
    if (p.grad().defined()) {
      const torch::Tensor g = p.grad().to(torch::kFloat).contiguous();
      std::memcpy(flat.data() + at, g.data_ptr<float>(), size_t(p.numel()) * sizeof(float));
    }
    at += size_t(p.numel());
  }
  allReduceSum(flat.data(), total);
  at = 0;
  for (auto& p : params) {
    torch::Tensor sum = torch::from_blob(flat.data() + at, p.sizes(), torch::kFloat).mul(scale).to(p.dtype());
    if (p.grad().defined()) p.mutable_grad().copy_(sum);
    else p.mutable_grad() = sum.clone();
    at += size_t(p.numel());
  }
}

void requireBatchSplits(const std::string& job, int batch) {
  const int n = ranks().size;
  if (batch % n != 0)
    throw InvalidArgument(job + ": a batch of " + std::to_string(batch) + " cannot be split over " + std::to_string(n) +
                          " ranks: make --batch a multiple of the ranks");
}

std::vector<const agent::EnvEpisode*> rankRows(const std::vector<const agent::EnvEpisode*>& batch) {
  const auto [from, to] = rankSlice(batch.size());
  return {batch.begin() + std::ptrdiff_t(from), batch.begin() + std::ptrdiff_t(to)};
}

void broadcastModule(torch::nn::Module& m) {
  if (ranks().size == 1) return;
  torch::NoGradGuard g;
  auto share = [](torch::Tensor t) {
    if (!t.defined() || t.numel() == 0) return;
    torch::Tensor c = t.contiguous();
    broadcastBytes(c.data_ptr(), size_t(c.numel()) * c.element_size());
    if (!c.is_same(t)) t.copy_(c);
  };
  for (auto& p : m.parameters()) share(p);
  for (auto& b : m.buffers()) share(b);
}

}  // namespace justask::train
