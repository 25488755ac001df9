#include "justask/agent/cnn.h"

#include "net_run.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <c10/core/InferenceMode.h>

#include <cmath>
#include <random>

#include "justask/agent/compute_threads.h"
#include "justask/core/error.h"

namespace justask::agent {

namespace {

std::string nodeName(int i) { return "node " + std::to_string(i); }

NetNode conv(int input, int in, int out, int k, int stride, int pad, bool relu) {
  NetNode n;
  n.op = NetOp::Conv;
  n.inputs = {input};
  n.inChannels = in;
  n.outChannels = out;
  n.kernel = k;
  n.stride = stride;
  n.pad = pad;
  n.relu = relu;
  n.weight.assign(size_t(out) * size_t(in) * size_t(k) * size_t(k), 0.0f);
  n.bias.assign(size_t(out), 0.0f);
  return n;
}

/// Output side of a conv / pool over `side` pixels.
int outSide(int side, int k, int stride, int pad) { return (side + 2 * pad - k) / stride + 1; }

}  // namespace

int NetSpec::channels(int node) const {
  if (node < 0) return inputChannels;
  const NetNode& n = nodes.at(size_t(node));
  switch (n.op) {
    case NetOp::Conv: return n.outChannels;
    default: return channels(n.inputs.at(0));
  }
}

int NetSpec::featureDim() const { return nodes.empty() ? 0 : channels(int(nodes.size()) - 1); }

int64_t NetSpec::multiplyAdds() const {
  std::vector<int> side(nodes.size());
  int64_t total = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const NetNode& n = nodes[i];
    const int in = n.inputs.at(0) < 0 ? inputSize : side[size_t(n.inputs[0])];
    switch (n.op) {
      case NetOp::Conv:
        side[i] = outSide(in, n.kernel, n.stride, n.pad);
        total += int64_t(side[i]) * side[i] * n.outChannels * n.inChannels * n.kernel * n.kernel;
        break;
      case NetOp::MaxPool: side[i] = outSide(in, n.kernel, n.stride, n.pad); break;
      case NetOp::Add: side[i] = in; break;
      case NetOp::GlobalAveragePool: side[i] = 1; break;
    }
  }
  return total;
}

std::size_t NetSpec::parameters() const {
  std::size_t p = 0;
  for (const auto& n : nodes) p += n.weight.size() + n.bias.size();
  return p;
}

void NetSpec::validate() const {
  if (inputChannels <= 0 || inputSize <= 0) throw InvalidArgument(name + ": input channels and size must be positive");
  if (nodes.empty()) throw InvalidArgument(name + ": no nodes");
  for (size_t i = 0; i < nodes.size(); ++i) {
    const NetNode& n = nodes[i];
    const std::string where = name + ": " + nodeName(int(i));
    const size_t want = n.op == NetOp::Add ? 2 : 1;
    if (n.inputs.size() != want) throw InvalidArgument(where + ": expected " + std::to_string(want) + " input(s)");
    for (int in : n.inputs) {
      if (in < -1 || in >= int(i)) throw InvalidArgument(where + ": input " + std::to_string(in) + " is not an earlier node");
    }
    switch (n.op) {
      case NetOp::Conv:
        if (channels(n.inputs[0]) != n.inChannels)
          throw InvalidArgument(where + ": conv expects " + std::to_string(n.inChannels) + " channels, its input has " +
                                std::to_string(channels(n.inputs[0])));
        if (n.kernel <= 0 || n.stride <= 0 || n.pad < 0 || n.outChannels <= 0)
          throw InvalidArgument(where + ": bad conv geometry");
        if (n.weight.size() != size_t(n.outChannels) * size_t(n.inChannels) * size_t(n.kernel) * size_t(n.kernel) ||
            n.bias.size() != size_t(n.outChannels))
          throw InvalidArgument(where + ": weight or bias size does not match the conv");
        break;
      case NetOp::MaxPool:
        if (n.kernel <= 0 || n.stride <= 0 || n.pad < 0) throw InvalidArgument(where + ": bad pool geometry");
        break;
      case NetOp::Add:
        if (channels(n.inputs[0]) != channels(n.inputs[1])) throw InvalidArgument(where + ": added inputs differ in channels");
        break;
      case NetOp::GlobalAveragePool: break;
    }
  }
  if (nodes.back().op != NetOp::GlobalAveragePool)
    throw InvalidArgument(name + ": the last node must be a global average pool (one vector per image)");
}

NetSpec defaultCnnSpec(const DefaultCnnLayout& layout) {
  NetSpec s;
  s.name = "justask_default_cnn";
  s.nodes.push_back(conv(-1, 3, layout.stemChannels, 4, 4, 0, true));
  int in = layout.stemChannels;
  for (int c : layout.channels) {
    s.nodes.push_back(conv(int(s.nodes.size()) - 1, in, c, 3, 2, 1, true));
    in = c;
  }
  NetNode gap;
  gap.op = NetOp::GlobalAveragePool;
  gap.inputs = {int(s.nodes.size()) - 1};
  s.nodes.push_back(gap);
  s.validate();
  return s;
}

NetSpec resnet50Spec(uint64_t seed) {
  NetSpec s;
  s.name = "resnet50_random";
  std::mt19937_64 rng(seed);
  auto he = [&](NetNode& n, float gain) {
    std::normal_distribution<float> d(0.0f, gain * std::sqrt(2.0f / float(n.inChannels * n.kernel * n.kernel)));
    for (auto& w : n.weight) w = d(rng);
    std::normal_distribution<float> b(0.0f, 0.01f);
    for (auto& v : n.bias) v = b(rng);
  };
  auto add = [&](NetNode n, float gain = 1.0f) {
    if (n.op == NetOp::Conv) he(n, gain);
    s.nodes.push_back(std::move(n));
    return int(s.nodes.size()) - 1;
  };
  int x = add(conv(-1, 3, 64, 7, 2, 3, true));
  NetNode pool;
  pool.op = NetOp::MaxPool;
  pool.inputs = {x};
  pool.kernel = 3;
  pool.stride = 2;
  pool.pad = 1;
  x = add(pool);
  int in = 64;
  const int widths[4] = {64, 128, 256, 512}, blocks[4] = {3, 4, 6, 3};
  for (int stage = 0; stage < 4; ++stage) {
    const int w = widths[stage], out = 4 * w;
    for (int b = 0; b < blocks[stage]; ++b) {
      const int stride = (b == 0 && stage > 0) ? 2 : 1;
      int y = add(conv(x, in, w, 1, 1, 0, true));
      y = add(conv(y, w, w, 3, stride, 1, true));
      // A small gain on the last conv of a block keeps random activations bounded.
      y = add(conv(y, w, out, 1, 1, 0, false), 0.2f);
      int shortcut = x;
      if (b == 0) shortcut = add(conv(x, in, out, 1, stride, 0, false));
      NetNode sum;
      sum.op = NetOp::Add;
      sum.inputs = {y, shortcut};
      sum.relu = true;
      x = add(sum);
      in = out;
    }
  }
  NetNode gap;
  gap.op = NetOp::GlobalAveragePool;
  gap.inputs = {x};
  add(gap);
  s.validate();
  return s;
}

struct TorchNet::Impl {
  NetSpec spec;  // geometry; weights live in the tensors
  std::vector<at::Tensor> weight, bias;
};

TorchNet::TorchNet(const NetSpec& spec, int threads) : impl_(std::make_unique<Impl>()) {
  spec.validate();
  setComputeThreads(threads);
  impl_->spec = spec;
  for (auto& n : impl_->spec.nodes) {
    at::Tensor w, b;
    if (n.op == NetOp::Conv) {
      w = at::from_blob(n.weight.data(), {n.outChannels, n.inChannels, n.kernel, n.kernel}, at::kFloat).clone();
      b = at::from_blob(n.bias.data(), {n.outChannels}, at::kFloat).clone();
      n.weight.clear();
      n.bias.clear();
    }
    impl_->weight.push_back(w);
    impl_->bias.push_back(b);
  }
}

TorchNet::~TorchNet() = default;

int TorchNet::dim() const { return impl_->spec.featureDim(); }

torch::Tensor runNetSpec(const NetSpec& s, const std::vector<torch::Tensor>& weight,
                         const std::vector<torch::Tensor>& bias, const torch::Tensor& x) {
  std::vector<at::Tensor> out(s.nodes.size());
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const NetNode& nd = s.nodes[i];
    const at::Tensor& a = nd.inputs[0] < 0 ? x : out[size_t(nd.inputs[0])];
    at::Tensor y;
    switch (nd.op) {
      case NetOp::Conv: y = at::conv2d(a, weight[i], bias[i], {nd.stride, nd.stride}, {nd.pad, nd.pad}); break;
      case NetOp::MaxPool: y = at::max_pool2d(a, {nd.kernel, nd.kernel}, {nd.stride, nd.stride}, {nd.pad, nd.pad}); break;
      case NetOp::Add: y = a + out[size_t(nd.inputs[1])]; break;
      case NetOp::GlobalAveragePool: y = a.mean({2, 3}, true); break;
    }
    if (nd.relu) y = at::relu(y);
    out[i] = y;
  }
  return out.back().reshape({x.size(0), -1});
}

std::vector<float> TorchNet::forward(const float* input, int n, int height, int width) const {
  c10::InferenceMode guard;
  const NetSpec& s = impl_->spec;
  at::Tensor x = at::from_blob(const_cast<float*>(input), {n, s.inputChannels, height, width}, at::kFloat);
  at::Tensor f = runNetSpec(s, impl_->weight, impl_->bias, x).contiguous();
  return std::vector<float>(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
}

}  // namespace justask::agent
