// EncoderBackward (agent/model.h): the decoder's backward pass, then the encoder's with the
// context gradient that the decoder's attention collected, gives the gradients of one plain
// backward pass through both, across a compaction of the batch.

#include <gtest/gtest.h>

#include <torch/torch.h>

#include <map>
#include <string>

#include "justask/agent/model.h"
#include "justask/core/error.h"

namespace {

using namespace justask::agent;

ModelConfig tinyConfig() {
  ModelConfig c;
  c.vocabSize = 20;
  c.featureSize = 8;
  c.wordEmbedding = 8;
  c.hidden = 16;
  c.actionEmbedding = 4;
  c.dropout = 0;  // both runs must see the same values
  c.featureDropout = 0;
  return c;
}

std::map<std::string, torch::Tensor> gradients(bool split) {
  torch::manual_seed(7);
  EnvDropModel model(tinyConfig());
  model->train();
  const int64_t B = 3, K = 4, F = model->config().viewFeatureSize(), A = model->config().angleSize;
  auto tokens = torch::randint(1, 20, {B, 6}, torch::kInt64);
  auto lengths = torch::tensor({6, 4, 5}, torch::kInt64);
  const auto encoded = model->encode(tokens, lengths);
  EncoderBackward encoderBackward(encoded);
  EncodedInstructions enc = split ? encoderBackward.decoderInput() : encoded;
  EXPECT_EQ(split, bool(enc.contextGradient));
  DecoderState state{enc.h, enc.h, enc.c};
  torch::Tensor loss = torch::zeros({});
  int64_t R = B;
  for (int t = 0; t < 4; ++t) {
    if (t == 2) {  // episode 1 ended: the batch keeps rows 0 and 2
      const auto idx = torch::tensor({0, 2}, torch::kInt64);
      state = {state.hTilde.index_select(0, idx), state.h.index_select(0, idx), state.c.index_select(0, idx)};
      enc.context = enc.context.index_select(0, idx);
      enc.mask = enc.mask.index_select(0, idx);
      if (enc.contextRows.defined()) enc.contextRows = enc.contextRows.index_select(0, idx);
      R = 2;
    }
    auto action = torch::randn({R, A});
    auto views = torch::randn({R, 36, F});
    auto candidates = torch::randn({R, K, F});
    auto candidateMask = torch::zeros({R, K}, torch::kBool);
    candidateMask.index_put_({0, K - 1}, true);
    auto [next, logits] = model->step(action, views, candidates, candidateMask, state, enc);
    state = next;
    loss = loss + torch::log_softmax(logits, 1).select(1, 0).sum() + model->value(state).sum() +
           (state.hTilde * torch::randn({R, model->config().hidden})).sum();
  }
  loss.backward();
  encoderBackward.run();
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : model->named_parameters()) {
    if (p.value().grad().defined()) out[p.key()] = p.value().grad().clone();
  }
  return out;
}

TEST(EncoderBackward, SplitBackwardGivesThePlainGradients) {
  const auto want = gradients(false);
  const auto got = gradients(true);
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [name, g] : want) {
    ASSERT_TRUE(got.count(name)) << name;
    EXPECT_TRUE(torch::allclose(got.at(name), g, 1e-4, 1e-6)) << name << "\n" << got.at(name) - g;
  }
  // The encoder's weights get their gradient through the context as well as the initial state.
  for (const std::string name : {"embedding.weight", "encoder_lstm.weight_ih_l0", "encoder_lstm.weight_hh_l0_reverse"}) {
    ASSERT_TRUE(got.count(name)) << name;
    EXPECT_GT(got.at(name).abs().sum().item<double>(), 0.0) << name;
  }
}

TEST(EncoderBackward, TheCollectorMustOutliveTheBackwardPass) {
  auto target = torch::randn({2, 5}).requires_grad_();
  auto context = torch::randn({2, 3, 5});
  torch::Tensor attended;
  {
    auto collect = ContextGradient::create();
    attended = attendFixedContext(target * 2, context, {}, collect, torch::arange(2, torch::kInt64)).first;
  }
  EXPECT_THROW(attended.sum().backward(), std::exception);
  EXPECT_THROW(attendFixedContext(torch::randn({2, 5}), context, {}, ContextGradient::create(), torch::arange(2, torch::kInt64)),
               justask::InvalidArgument);
}

}  // namespace
