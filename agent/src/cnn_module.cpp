#include "justask/agent/cnn_module.h"

#include <torch/torch.h>

#include "justask/core/ranks.h"

namespace justask::agent {

namespace {

/// y = the sum of x over the ranks (every rank gets it). Its gradient is the sum over the ranks
/// of the gradients of y: each rank's loss depends on every rank's x through y.
struct RankSum : torch::autograd::Function<RankSum> {
  static torch::Tensor sum(const torch::Tensor& t) {
    torch::Tensor y = t.detach().to(torch::kFloat).contiguous().clone();
    allReduceSum(y.data_ptr<float>(), size_t(y.numel()));
    return y.to(t.dtype());
  }
  static torch::Tensor forward(torch::autograd::AutogradContext*, const torch::Tensor& x) { return sum(x); }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext*, torch::autograd::tensor_list g) {
    return {sum(g[0])};
  }
};

/// Training-mode batch norm over the rows of every rank (synchronised batch norm): the mean and
/// the biased variance of the whole batch normalise, the running statistics move as
/// torch::nn::BatchNorm2d's do (momentum, unbiased variance), the same on every rank.
torch::Tensor rankBatchNorm(torch::nn::BatchNorm2dImpl& bn, const torch::Tensor& x) {
  double count = double(x.numel() / x.size(1));
  allReduceSum(&count, 1);
  const torch::Tensor mean = RankSum::apply(x.sum({0, 2, 3})) / count;
  const torch::Tensor centred = x - mean.view({1, -1, 1, 1});
  const torch::Tensor var = RankSum::apply(centred.square().sum({0, 2, 3})) / count;
  {
    torch::NoGradGuard nograd;
    const double m = bn.options.momentum().value_or(0.1);
    bn.running_mean.mul_(1 - m).add_(mean.detach(), m);
    bn.running_var.mul_(1 - m).add_(var.detach() * (count / std::max(1.0, count - 1)), m);
    bn.num_batches_tracked.add_(1);
  }
  const torch::Tensor scale = bn.weight * torch::rsqrt(var + bn.options.eps());
  return centred * scale.view({1, -1, 1, 1}) + bn.bias.view({1, -1, 1, 1});
}

}  // namespace

DefaultCnnImpl::DefaultCnnImpl(const DefaultCnnLayout& layout, int roomClasses, int categories) : layout_(layout) {
  const NetSpec spec = defaultCnnSpec(layout);
  int k = 0;
  for (const NetNode& n : spec.nodes) {
    if (n.op != NetOp::Conv) continue;
    auto c = register_module("conv" + std::to_string(k),
                             torch::nn::Conv2d(torch::nn::Conv2dOptions(n.inChannels, n.outChannels, n.kernel)
                                                   .stride(n.stride)
                                                   .padding(n.pad)
                                                   .bias(false)));
    torch::nn::init::kaiming_normal_(c->weight, 0.0, torch::kFanOut, torch::kReLU);
    auto b = register_module("bn" + std::to_string(k), torch::nn::BatchNorm2d(n.outChannels));
    convs_.push_back(c);
    norms_.push_back(b);
    ++k;
  }
  const int d = spec.featureDim();
  roomHead_ = register_module("room_head", torch::nn::Linear(d, roomClasses));
  categoryHead_ = register_module("category_head", torch::nn::Linear(d, categories));
}

torch::Tensor DefaultCnnImpl::features(const torch::Tensor& x) {
  torch::Tensor y = x;
  // Under mpirun each rank holds a slice of the batch: batch norm's statistics are the whole
  // batch's, as in one process.
  const bool synced = is_training() && ranks().size > 1;
  for (size_t i = 0; i < convs_.size(); ++i) {
    const torch::Tensor c = convs_[i]->forward(y);
    y = torch::relu(synced ? rankBatchNorm(*norms_[i], c) : norms_[i]->forward(c));
  }
  return y.mean({2, 3});
}

std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> DefaultCnnImpl::forward(const torch::Tensor& x) {
  torch::Tensor f = features(x);
  return {f, roomHead_->forward(f), categoryHead_->forward(f)};
}

NetSpec DefaultCnnImpl::toSpec() const {
  NetSpec spec = defaultCnnSpec(layout_);
  torch::NoGradGuard nograd;
  size_t k = 0;
  for (NetNode& n : spec.nodes) {
    if (n.op != NetOp::Conv) continue;
    const auto& bn = norms_[k];
    const double eps = bn->options.eps();
    // y = gamma (conv(x) - mean) / sqrt(var + eps) + beta  ->  conv'(x) + b'
    torch::Tensor scale = bn->weight / torch::sqrt(bn->running_var + eps);
    torch::Tensor w = (convs_[k]->weight * scale.view({-1, 1, 1, 1})).contiguous().to(torch::kFloat);
    torch::Tensor b = (bn->bias - bn->running_mean * scale).contiguous().to(torch::kFloat);
    n.weight.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
    n.bias.assign(b.data_ptr<float>(), b.data_ptr<float>() + b.numel());
    ++k;
  }
  spec.validate();
  return spec;
}

}  // namespace justask::agent
