// attendGatheredContext (agent/fixed_context_attention.h) and the model step over ViewRows
// (agent/model.h): a context read where it lies gives the values and gradients of the same
// context copied into one tensor.

#include <gtest/gtest.h>

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "justask/agent/fixed_context_attention.h"
#include "justask/agent/model.h"
#include "justask/core/error.h"

namespace {

using namespace justask::agent;

// B rows of N entries over D image and A angle floats; row 1 entry 2 has no image and row 0
// entry 1 no angle part (zeros); with `dropout`, a random 0x00 / 0xFF mask and scale 1 / 0.7.
c10::intrusive_ptr<GatheredContext> makeContext(int64_t B, int64_t N, int64_t D, int64_t A, bool dropout,
                                                torch::Tensor& images, torch::Tensor& angles) {
  images = torch::randn({B * N, std::max<int64_t>(D, 1)});
  angles = torch::randn({B * N, A});
  auto c = c10::make_intrusive<GatheredContext>();
  c->B = B;
  c->N = N;
  c->D = D;
  c->A = A;
  for (int64_t e = 0; e < B * N; ++e) {
    c->images.push_back(D > 0 && e != 1 * N + 2 ? images[e].data_ptr<float>() : nullptr);
    c->angles.push_back(e != 1 ? angles[e].data_ptr<float>() : nullptr);
  }
  if (dropout) {
    c->keep = (torch::rand({B * N * D}) < 0.7).to(torch::kUInt8) * 255;
    c->scale = float(1.0 / 0.7);
  }
  return c;
}

struct Result {
  torch::Tensor attended, logits, grad;
};

template <class Attend>
Result run(Attend attend, const torch::Tensor& mask, int64_t C) {
  torch::manual_seed(3);
  auto target = torch::randn({3, C}).requires_grad_();
  auto [attended, logits] = attend(torch::tanh(target), mask);
  const auto finite = mask.defined() ? logits.masked_fill(mask, 0.0) : logits;
  auto loss = (attended * torch::randn(attended.sizes())).sum() + (finite * torch::randn(finite.sizes())).sum();
  loss.backward();
  return {attended.detach(), logits.detach(), target.grad()};
}

TEST(GatheredContext, AttentionEqualsTheDenseContexts) {
  const int64_t B = 3, N = 5, A = 7;
  auto mask = torch::zeros({B, N}, torch::kBool);
  mask.index_put_({2, torch::indexing::Slice(3, N)}, true);
  // D = 35: the 16-wide loop and its tail; D = 0: angle features only (blind).
  for (int64_t D : {int64_t(35), int64_t(32), int64_t(0)}) {
    for (bool dropout : {false, true}) {
      for (const auto& m : {torch::Tensor(), mask}) {
        SCOPED_TRACE("D " + std::to_string(D) + (dropout ? " dropout" : "") + (m.defined() ? " masked" : ""));
        torch::manual_seed(1);
        torch::Tensor images, angles;
        const auto context = makeContext(B, N, D, A, dropout && D > 0, images, angles);
        const auto dense = context->dense();
        ASSERT_EQ(dense.sizes(), (std::vector<int64_t>{B, N, D + A}));
        if (D > 0) {
          EXPECT_TRUE(torch::equal(dense[1][2].narrow(0, 0, D), torch::zeros({D})));
          if (dropout) {
            const auto kept = context->keep.view({B, N, D}) != 0;
            const auto image = dense.narrow(2, 0, D);
            EXPECT_EQ(image.masked_select(~kept).abs().sum().item<float>(), 0.0f);
            EXPECT_TRUE(torch::allclose(image[0][0], images[0].narrow(0, 0, D) * context->keep.narrow(0, 0, D).to(torch::kFloat) / 255.0 / 0.7));
            EXPECT_GT(kept.sum().item<int64_t>(), 0);
            EXPECT_LT(kept.sum().item<int64_t>(), B * N * D);
          }
        }
        EXPECT_TRUE(torch::equal(dense[0][1].narrow(0, D, A), torch::zeros({A})));
        const Result want = run([&](auto t, auto k) { return attendFixedContext(t, dense, k); }, m, D + A);
        const Result got = run([&](auto t, auto k) { return attendGatheredContext(t, context, k); }, m, D + A);
        EXPECT_TRUE(torch::allclose(got.attended, want.attended, 1e-5, 1e-5));
        EXPECT_TRUE(torch::equal(torch::isinf(got.logits), torch::isinf(want.logits)));
        const auto finite = torch::isfinite(want.logits);
        EXPECT_TRUE(torch::allclose(got.logits.masked_select(finite), want.logits.masked_select(finite), 1e-5, 1e-5));
        ASSERT_TRUE(got.grad.defined());
        EXPECT_TRUE(torch::allclose(got.grad, want.grad, 1e-5, 1e-5)) << got.grad - want.grad;
      }
    }
  }
}

TEST(GatheredContext, RejectsContextsThatDoNotMatch) {
  torch::Tensor images, angles;
  auto context = makeContext(2, 3, 4, 5, true, images, angles);
  EXPECT_THROW(attendGatheredContext(torch::randn({2, 8}), context), justask::InvalidArgument);
  EXPECT_THROW(attendGatheredContext(torch::randn({3, 9}), context), justask::InvalidArgument);
  EXPECT_THROW(attendGatheredContext(torch::randn({2, 9}), context, torch::zeros({2, 4}, torch::kBool)),
               justask::InvalidArgument);
  context->keep = context->keep.narrow(0, 0, 10);
  EXPECT_THROW(attendGatheredContext(torch::randn({2, 9}), context), justask::InvalidArgument);
  context = makeContext(2, 3, 4, 5, false, images, angles);
  context->angles.pop_back();
  EXPECT_THROW(attendGatheredContext(torch::randn({2, 9}), context), justask::InvalidArgument);
}

// The model's step over gathered views and candidates against the same features as tensors:
// values, every parameter's gradient, and (with the feature dropout on and D a multiple of 16)
// the same random draws, so the same masks.
struct StepRun {
  torch::Tensor logits, hTilde;
  std::map<std::string, torch::Tensor> grads;
};

ModelConfig stepConfig() {
  ModelConfig c;
  c.vocabSize = 20;
  c.featureSize = 32;
  c.wordEmbedding = 8;
  c.hidden = 16;
  c.actionEmbedding = 4;
  return c;
}

GatheredContext emptyContext(int64_t B, int64_t N, const ModelConfig& c) {
  GatheredContext g;
  g.B = B;
  g.N = N;
  g.D = c.featureSize;
  g.A = c.angleSize;
  g.images.assign(size_t(B * N), nullptr);
  g.angles.assign(size_t(B * N), nullptr);
  return g;
}

StepRun stepRun(bool gathered, bool training) {
  torch::manual_seed(9);
  const ModelConfig c = stepConfig();
  EnvDropModel model(c);
  model->train(training);
  const int64_t B = 3, K = 4, D = c.featureSize, A = c.angleSize, F = D + A;
  // A feature store of 5 viewpoints and an angle table of 2 headings; at step t row b looks at
  // viewpoint (2b + t) % 5 with heading b % 2. Candidates: views 3 and 7 of that viewpoint with
  // their own angle features, STOP (zeros), and for row 1 the ask action (ones); row 0's last
  // entry is padding.
  const auto store = torch::randn({5, 36, D});
  const auto table = torch::randn({2, 36, A});
  const auto candAngles = torch::randn({B, 2, A});
  const auto ones = torch::ones({F});
  auto tokens = torch::randint(1, 20, {B, 6}, torch::kInt64);
  const auto enc = model->encode(tokens, torch::tensor({6, 4, 5}, torch::kInt64));
  DecoderState state{enc.h, enc.h, enc.c};
  torch::Tensor loss = torch::zeros({}), logits;
  for (int t = 0; t < 2; ++t) {
    auto action = torch::randn({B, A});
    auto candidateMask = torch::zeros({B, K}, torch::kBool);
    candidateMask.index_put_({0, K - 1}, true);
    std::pair<DecoderState, torch::Tensor> out;
    if (gathered) {
      auto views = emptyContext(B, 36, c), cands = emptyContext(B, K, c);
      for (int64_t b = 0; b < B; ++b) {
        const auto vp = store[(2 * b + t) % 5];
        for (int64_t v = 0; v < 36; ++v) {
          views.images[size_t(b * 36 + v)] = vp[v].data_ptr<float>();
          views.angles[size_t(b * 36 + v)] = table[b % 2][v].data_ptr<float>();
        }
        for (int64_t k = 0; k < 2; ++k) {
          cands.images[size_t(b * K + k)] = vp[3 + 4 * k].data_ptr<float>();
          cands.angles[size_t(b * K + k)] = candAngles[b][k].data_ptr<float>();
        }
        if (b == 1) {
          cands.images[size_t(b * K + 3)] = ones.data_ptr<float>();
          cands.angles[size_t(b * K + 3)] = ones.data_ptr<float>();
        }
      }
      out = model->step(action, views, cands, candidateMask, state, enc);
    } else {
      std::vector<torch::Tensor> views;
      auto cands = torch::zeros({B, K, F});
      for (int64_t b = 0; b < B; ++b) {
        const auto vp = store[(2 * b + t) % 5];
        views.push_back(torch::cat({vp, table[b % 2]}, 1));
        for (int64_t k = 0; k < 2; ++k) cands[b][k] = torch::cat({vp[3 + 4 * k], candAngles[b][k]});
      }
      cands[1][3] = ones;
      out = model->step(action, torch::stack(views), cands, candidateMask, state, enc);
    }
    state = out.first;
    logits = out.second;
    loss = loss + torch::log_softmax(logits, 1).select(1, 0).sum() + (state.hTilde * torch::randn({B, c.hidden})).sum();
  }
  loss.backward();
  StepRun r{logits.detach(), state.hTilde.detach(), {}};
  for (const auto& p : model->named_parameters()) {
    if (p.value().grad().defined()) r.grads[p.key()] = p.value().grad().clone();
  }
  return r;
}

TEST(GatheredContext, ModelStepOverGatheredFeaturesEqualsTheTensors) {
  for (bool training : {false, true}) {
    SCOPED_TRACE(training ? "training (dropout)" : "evaluation");
    const StepRun want = stepRun(false, training), got = stepRun(true, training);
    EXPECT_TRUE(torch::equal(torch::isinf(got.logits), torch::isinf(want.logits)));
    const auto finite = torch::isfinite(want.logits);
    EXPECT_TRUE(torch::allclose(got.logits.masked_select(finite), want.logits.masked_select(finite), 1e-5, 1e-5))
        << got.logits - want.logits;
    EXPECT_TRUE(torch::allclose(got.hTilde, want.hTilde, 1e-5, 1e-5));
    ASSERT_EQ(got.grads.size(), want.grads.size());
    for (const auto& [name, g] : want.grads) {
      ASSERT_TRUE(got.grads.count(name)) << name;
      EXPECT_TRUE(torch::allclose(got.grads.at(name), g, 1e-4, 1e-5)) << name;
    }
    for (const char* name : {"feature_attention.linear_in.weight", "candidate_attention.linear_in.weight"}) {
      EXPECT_GT(got.grads.at(name).abs().sum().item<double>(), 0.0) << name;
    }
  }
  // Dropout changes the values: the training run is not the evaluation run.
  EXPECT_FALSE(torch::allclose(stepRun(true, true).logits, stepRun(true, false).logits, 1e-3, 1e-3));
}

TEST(GatheredContext, ModelStepRejectsFeaturesOfTheWrongShape) {
  const ModelConfig c = stepConfig();
  EnvDropModel model(c);
  const auto enc = model->encode(torch::randint(1, 20, {2, 4}, torch::kInt64), torch::tensor({4, 3}, torch::kInt64));
  const DecoderState state{enc.h, enc.h, enc.c};
  const auto action = torch::randn({2, c.angleSize});
  const auto mask = torch::zeros({2, 3}, torch::kBool);
  auto views = emptyContext(2, 36, c), cands = emptyContext(2, 3, c);
  EXPECT_NO_THROW(model->step(action, views, cands, mask, state, enc));
  auto wrong = views;
  wrong.D = 16;  // the model expects 32
  EXPECT_THROW(model->step(action, wrong, cands, mask, state, enc), justask::InvalidArgument);
  wrong = emptyContext(2, 35, c);
  EXPECT_THROW(model->step(action, wrong, cands, mask, state, enc), justask::InvalidArgument);
  wrong = views;
  wrong.images.pop_back();
  EXPECT_THROW(model->step(action, wrong, cands, mask, state, enc), justask::InvalidArgument);
  EXPECT_THROW(model->step(action, views, cands, torch::zeros({2, 4}, torch::kBool), state, enc),
               justask::InvalidArgument);
}

}  // namespace

namespace {

// The feature dropout's masks (model.cpp, DropoutMask): about p of the image elements dropped,
// the others scaled by 1 / (1 - p), the angle part kept, the same masks from the same seed.
// step() applies the dropout to a view tensor that takes no gradient in place, so the views
// show the mask afterwards.
torch::Tensor droppedViews(uint64_t seed) {
  const ModelConfig c = stepConfig();
  EnvDropModel model(c);
  model->train();
  const int64_t B = 64;
  const auto enc = model->encode(torch::randint(1, 20, {B, 4}, torch::kInt64), torch::full({B}, 4, torch::kInt64));
  const DecoderState state{enc.h, enc.h, enc.c};
  auto views = torch::ones({B, 36, c.featureSize + c.angleSize});
  torch::manual_seed(seed);
  model->step(torch::randn({B, c.angleSize}), views, torch::randn({B, 3, c.featureSize + c.angleSize}),
              torch::zeros({B, 3}, torch::kBool), state, enc);
  return views;
}

TEST(GatheredContext, FeatureDropoutDropsAboutPOfTheImageFeatures) {
  const ModelConfig c = stepConfig();
  const auto views = droppedViews(4);
  const auto image = views.narrow(2, 0, c.featureSize);
  const double dropped = image.eq(0).to(torch::kDouble).mean().item<double>();
  EXPECT_NEAR(dropped, c.featureDropout, 0.01);  // 73,728 elements: sd 0.0017
  EXPECT_TRUE(torch::allclose(image.masked_select(image.ne(0)), torch::full({1}, 1.0 / (1.0 - c.featureDropout))));
  EXPECT_TRUE(torch::equal(views.narrow(2, c.featureSize, c.angleSize), torch::ones({64, 36, c.angleSize})));
  EXPECT_TRUE(torch::equal(droppedViews(4), views));
  EXPECT_FALSE(torch::equal(droppedViews(5), views));
  // No run of 16 elements (one generator step) is all kept or all dropped in the same places
  // as its neighbour: the mask is not periodic in the draws.
  const auto flat = image.reshape({-1, 16}).ne(0);
  EXPECT_FALSE(torch::equal(flat.narrow(0, 0, flat.size(0) - 1), flat.narrow(0, 1, flat.size(0) - 1)));
}

}  // namespace
