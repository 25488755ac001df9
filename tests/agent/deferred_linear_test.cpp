// deferredLinear (agent/deferred_linear.h): the values and gradients of torch::linear, the
// weight's gradient formed once at the end of the backward pass.

#include <gtest/gtest.h>

#include <torch/torch.h>

#include "justask/agent/deferred_linear.h"

namespace {

using justask::agent::deferredLinear;

struct Grads {
  torch::Tensor y, w, b, x1, x2;
};

// Three uses of one weight in one graph (the second use depends on the first, as decoder steps
// do), with and without the bias; `lin` is torch::linear or deferredLinear.
template <class Lin>
Grads run(Lin lin, int backwardPasses) {
  torch::manual_seed(3);
  auto w = torch::randn({5, 4}).requires_grad_();
  auto b = torch::randn({5}).requires_grad_();
  auto x1 = torch::randn({3, 4}).requires_grad_();
  auto x2 = torch::randn({2, 4}).requires_grad_();
  auto r1 = torch::randn({3, 5}), r2 = torch::randn({3, 5}), r3 = torch::randn({2, 5});
  torch::Tensor y;
  for (int pass = 0; pass < backwardPasses; ++pass) {
    auto y1 = lin(x1, w, b);
    auto y2 = lin(torch::tanh(y1).narrow(1, 0, 4), w, b);
    auto y3 = lin(x2, w, torch::Tensor());
    auto loss = (y1 * r1).sum() + (y2 * r2).sum() + (y3 * r3).sum();
    loss.backward();
    y = y2.detach();
  }
  return {y, w.grad(), b.grad(), x1.grad(), x2.grad()};
}

TEST(DeferredLinear, ValuesAndGradientsAreTorchLinears) {
  for (int passes : {1, 2}) {  // two passes: the weight's gradient accumulates
    const Grads want = run([](auto x, auto w, auto b) { return torch::linear(x, w, b); }, passes);
    const Grads got = run([](auto x, auto w, auto b) { return deferredLinear(x, w, b); }, passes);
    EXPECT_TRUE(torch::equal(got.y, want.y)) << "forward values differ";
    ASSERT_TRUE(got.w.defined());
    EXPECT_TRUE(torch::allclose(got.w, want.w, 1e-5, 1e-6)) << got.w << want.w;
    EXPECT_TRUE(torch::allclose(got.b, want.b, 1e-5, 1e-6));
    EXPECT_TRUE(torch::allclose(got.x1, want.x1, 1e-5, 1e-6));
    EXPECT_TRUE(torch::allclose(got.x2, want.x2, 1e-5, 1e-6));
    EXPECT_GT(got.w.abs().sum().item<double>(), 0.0);
  }
}

TEST(DeferredLinear, WithoutGradModeIsTorchLinear) {
  torch::NoGradGuard noGrad;
  auto w = torch::randn({5, 4}).requires_grad_();
  auto x = torch::randn({3, 4});
  EXPECT_TRUE(torch::equal(deferredLinear(x, w), torch::linear(x, w)));
}

}  // namespace
