#include "justask/agent/pixel_input.h"

#include <torch/torch.h>

#include "justask/core/error.h"
#include "justask/features/feature_store.h"

#include "net_run.h"

namespace justask::agent {

NetModuleImpl::NetModuleImpl(const NetSpec& spec) : spec_(spec) {
  spec_.validate();
  for (size_t i = 0; i < spec_.nodes.size(); ++i) {
    NetNode& n = spec_.nodes[i];
    torch::Tensor w, b;
    if (n.op == NetOp::Conv) {
      w = register_parameter("w" + std::to_string(i),
                             torch::from_blob(n.weight.data(), {n.outChannels, n.inChannels, n.kernel, n.kernel}).clone());
      b = register_parameter("b" + std::to_string(i), torch::from_blob(n.bias.data(), {n.outChannels}).clone());
      n.weight.clear();
      n.bias.clear();
    }
    weight_.push_back(w);
    bias_.push_back(b);
  }
}

torch::Tensor NetModuleImpl::forward(const torch::Tensor& x) { return runNetSpec(spec_, weight_, bias_, x); }

NetSpec NetModuleImpl::toSpec() const {
  NetSpec s = spec_;
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    if (s.nodes[i].op != NetOp::Conv) continue;
    const torch::Tensor w = weight_[i].detach().contiguous(), b = bias_[i].detach().contiguous();
    s.nodes[i].weight.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
    s.nodes[i].bias.assign(b.data_ptr<float>(), b.data_ptr<float>() + b.numel());
  }
  return s;
}

PixelInput::PixelInput(const features::ViewImageSet& images, const navgraph::NavGraphSet& graphs, const NetSpec& cnn,
                       const features::Preprocess& pre)
    : images_(images), graphs_(graphs), cnn_(nullptr), pre_(pre) {
  if (cnn.inputChannels != 3) throw InvalidArgument("end-to-end CNN '" + cnn.name + "' needs 3 input channels, has " + std::to_string(cnn.inputChannels));
  NetSpec spec = cnn;
  spec.inputSize = images.size();  // the views' size (the nets here are fully convolutional)
  cnn_ = NetModule(spec);
  mean_ = torch::tensor({pre.mean[0], pre.mean[1], pre.mean[2]}).view({1, 3, 1, 1});
  std_ = torch::tensor({pre.std[0], pre.std[1], pre.std[2]}).view({1, 3, 1, 1});
  table_.resize(size_t(graphs.size()));
  for (int s = 0; s < graphs.size(); ++s) {
    const navgraph::NavGraph& g = graphs.at(s);
    table_[size_t(s)].assign(size_t(g.size()), nullptr);
    for (int v = 0; v < g.size(); ++v) table_[size_t(s)][size_t(v)] = images.find(g.scan(), g.viewpoint(v).id);
  }
}

torch::Tensor PixelInput::input(int scan, int vp) const {
  const uint8_t* p = table_[size_t(scan)][size_t(vp)];
  if (!p) {
    const navgraph::NavGraph& g = graphs_.at(scan);
    throw NotFound("rendered views: none for " + features::FeatureStore::key(g.scan(), g.viewpoint(vp).id));
  }
  const int S = images_.size();
  // [36, S, S, 3] bytes -> [36, 3, S, S] floats, (x * scale - mean) / std per channel.
  torch::Tensor x = torch::from_blob(const_cast<uint8_t*>(p), {36, S, S, 3}, torch::kUInt8).permute({0, 3, 1, 2});
  if (pre_.bgr) x = x.flip(1);
  x = x.to(torch::kFloat) * pre_.scale;
  return ((x - mean_) / std_).contiguous();
}

torch::Tensor PixelInput::features(const std::vector<std::pair<int, int>>& viewpoints) {
  const int64_t n = int64_t(viewpoints.size());
  if (n == 0) return torch::zeros({0, 36, dim()});
  std::vector<torch::Tensor> in;
  in.reserve(viewpoints.size());
  for (const auto& [scan, vp] : viewpoints) in.push_back(input(scan, vp));
  return cnn_->forward(torch::cat(in, 0)).view({n, 36, -1});
}

}  // namespace justask::agent
