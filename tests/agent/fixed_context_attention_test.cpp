// attendFixedContext (agent/fixed_context_attention.h): the values and the target's gradient of
// EnvDrop's soft dot attention written with torch::bmm.

#include <gtest/gtest.h>

#include <torch/torch.h>

#include <limits>

#include "justask/agent/fixed_context_attention.h"
#include "justask/core/error.h"

namespace {

using justask::agent::attendFixedContext;

std::pair<torch::Tensor, torch::Tensor> reference(const torch::Tensor& target, const torch::Tensor& context,
                                                  const torch::Tensor& mask) {
  auto logits = torch::bmm(context, target.unsqueeze(2)).squeeze(2);
  if (mask.defined()) logits = logits.masked_fill(mask, -std::numeric_limits<float>::infinity());
  auto weights = torch::softmax(logits, 1);
  return {torch::bmm(weights.unsqueeze(1), context).squeeze(1), logits};
}

struct Result {
  torch::Tensor attended, logits, grad;
};

// The loss uses the attended vector, the logits (finite entries only, as a cross entropy over
// candidates would), or both.
template <class Attend>
Result run(Attend attend, const torch::Tensor& mask, bool useAttended, bool useLogits) {
  torch::manual_seed(5);
  const int64_t B = 4, N = 7, C = 19;  // C not a multiple of 8: the dot product's tail
  auto context = torch::randn({B, N, C});
  auto target = torch::randn({B, C}).requires_grad_();
  auto r1 = torch::randn({B, C}), r2 = torch::randn({B, N});
  auto [attended, logits] = attend(torch::tanh(target), context, mask);
  torch::Tensor loss = torch::zeros({});
  if (useAttended) loss = loss + (attended * r1).sum();
  if (useLogits) {
    const auto finite = mask.defined() ? logits.masked_fill(mask, 0.0) : logits;
    loss = loss + (finite * r2).sum() + torch::log_softmax(logits, 1).select(1, 0).sum();
  }
  loss.backward();
  return {attended.detach(), logits.detach(), target.grad()};
}

TEST(FixedContextAttention, ValuesAndGradientsAreTheBmmForm) {
  auto mask = torch::zeros({4, 7}, torch::kBool);
  mask.index_put_({1, torch::indexing::Slice(3, 7)}, true);
  mask.index_put_({2, 6}, true);
  for (const auto& m : {torch::Tensor(), mask}) {
    for (auto [useAttended, useLogits] : {std::pair{true, false}, {false, true}, {true, true}}) {
      SCOPED_TRACE(std::string(m.defined() ? "masked" : "no mask") + (useAttended ? " attended" : "") +
                   (useLogits ? " logits" : ""));
      const Result want = run(reference, m, useAttended, useLogits);
      const Result got = run([](auto t, auto c, auto k) { return attendFixedContext(t, c, k); }, m, useAttended, useLogits);
      EXPECT_TRUE(torch::allclose(got.attended, want.attended, 1e-5, 1e-6));
      EXPECT_TRUE(torch::equal(torch::isinf(got.logits), torch::isinf(want.logits)));
      const auto finite = torch::isfinite(want.logits);
      EXPECT_TRUE(torch::allclose(got.logits.masked_select(finite), want.logits.masked_select(finite), 1e-5, 1e-6));
      ASSERT_TRUE(got.grad.defined());
      EXPECT_TRUE(torch::allclose(got.grad, want.grad, 1e-5, 1e-6)) << got.grad << want.grad;
      EXPECT_GT(got.grad.abs().sum().item<double>(), 0.0);
    }
  }
}

TEST(FixedContextAttention, RejectsBadShapesAndAContextThatNeedsAGradient) {
  EXPECT_THROW(attendFixedContext(torch::randn({2, 3}), torch::randn({2, 4, 5}), {}), justask::InvalidArgument);
  EXPECT_THROW(attendFixedContext(torch::randn({2, 3}), torch::randn({2, 4, 3}), torch::zeros({2, 3}, torch::kBool)),
               justask::InvalidArgument);
  EXPECT_THROW(attendFixedContext(torch::randn({2, 3}), torch::randn({2, 4, 3}).requires_grad_(), {}),
               justask::InvalidArgument);
}

}  // namespace
