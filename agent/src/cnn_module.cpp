#include "justask/agent/cnn_module.h"

#include <torch/torch.h>

namespace justask::agent {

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
  for (size_t i = 0; i < convs_.size(); ++i) y = torch::relu(norms_[i]->forward(convs_[i]->forward(y)));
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
