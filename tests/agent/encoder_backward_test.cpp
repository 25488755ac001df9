// EncoderBackward (agent/model.h): the decoder's backward pass, then the encoder's with the
// context gradient that the decoder's attention collected, gives the gradients of one plain
// backward pass through both, across a compaction of the batch.

#include <gtest/gtest.h>

#include <torch/torch.h>

#include <map>
#include <string>

#include "justask/agent/encoder_backward.h"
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

using Gradients = std::map<std::string, torch::Tensor>;

Gradients parameterGradients(EnvDropModel& model) {
  Gradients out;
  for (const auto& p : model->named_parameters()) {
    if (p.value().grad().defined()) out[p.key()] = p.value().grad().clone();
  }
  return out;
}

void expectSameGradients(const Gradients& got, const Gradients& want) {
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [name, g] : want) {
    ASSERT_TRUE(got.count(name)) << name;
    EXPECT_TRUE(torch::allclose(got.at(name), g, 1e-4, 1e-6)) << name << "\n" << got.at(name) - g;
  }
}

Gradients gradients(bool split) {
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
  return parameterGradients(model);
}

TEST(EncoderBackward, SplitBackwardGivesThePlainGradients) {
  const auto want = gradients(false);
  const auto got = gradients(true);
  expectSameGradients(got, want);
  // The encoder's weights get their gradient through the context as well as the initial state.
  for (const std::string name : {"embedding.weight", "encoder_lstm.weight_ih_l0", "encoder_lstm.weight_hh_l0_reverse"}) {
    ASSERT_TRUE(got.count(name)) << name;
    EXPECT_GT(got.at(name).abs().sum().item<double>(), 0.0) << name;
  }
}

// The encoder's LSTM written out over the packed sequence (model.cpp) against torch's.
Gradients encodeGradients(bool packed, EncodedInstructions* out) {
  torch::manual_seed(11);
  EnvDropModel model(tinyConfig());
  model->train();
  auto tokens = torch::randint(1, 20, {4, 7}, torch::kInt64);
  auto lengths = torch::tensor({4, 6, 1, 5}, torch::kInt64);  // unsorted, the longest not first
  EncodedInstructions e;
  if (packed) {
    const int64_t maxLen = 6;
    auto emb = model->embedding(tokens.narrow(1, 0, maxLen));
    auto seq = torch::nn::utils::rnn::pack_padded_sequence(emb, lengths, true, false);
    auto [o, hc] = model->encoderLstm->forward_with_packed_input(seq);
    auto [ctx, unused] = torch::nn::utils::rnn::pad_packed_sequence(o, true, 0.0, maxLen);
    const auto hn = std::get<0>(hc), cn = std::get<1>(hc);
    e.h = torch::tanh(model->encoderToDecoder(torch::cat({hn[0], hn[1]}, 1)));
    e.c = torch::cat({cn[0], cn[1]}, 1);
    e.context = ctx;
  } else {
    e = model->encode(tokens, lengths);
  }
  auto loss = (e.context * torch::randn(e.context.sizes())).sum() + (e.h * torch::randn(e.h.sizes())).sum() +
              (e.c * torch::randn(e.c.sizes())).sum();
  loss.backward();
  *out = e;
  return parameterGradients(model);
}

TEST(EncoderBackward, EncoderLstmEqualsTorchsOverAPackedSequence) {
  EncodedInstructions want, got;
  const auto gWant = encodeGradients(true, &want);
  const auto gGot = encodeGradients(false, &got);
  EXPECT_TRUE(torch::allclose(got.context, want.context, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(got.h, want.h, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(got.c, want.c, 1e-5, 1e-6));
  EXPECT_EQ(got.context.index({2, torch::indexing::Slice(1)}).abs().sum().item<float>(), 0.0f) << "padding is zero";
  expectSameGradients(gGot, gWant);
  EXPECT_EQ(gGot.count("encoder_lstm.bias_hh_l0_reverse"), 1u);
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
