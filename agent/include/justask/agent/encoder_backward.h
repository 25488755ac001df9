#pragma once
// Training speed plumbing of the EnvDrop model (model.h): the encoder's backward pass deferred
// until the decoder's is done, so that no dense context gradient is formed per decoder step.

#include "justask/agent/fixed_context_attention.h"
#include "justask/agent/model.h"

namespace justask::agent {

/// The encoder's backward pass, run once after the decoder's. The decoder gets the encoding
/// detached (context, and h and c as leaves that take a gradient); after the decoder's
/// backward pass, run() sends the gradients that the decoder left on them, the context's
/// formed by ContextGradient, through the encoder. The same gradients as one backward pass
/// through both (up to the order of float sums), without a dense context gradient per step.
/// Outside grad mode, or for an encoding that needs no gradient, the decoder gets it as it is
/// and run() does nothing.
class EncoderBackward {
 public:
  explicit EncoderBackward(const EncodedInstructions& encoded);
  const EncodedInstructions& decoderInput() const { return decoder_; }
  void run();

 private:
  EncodedInstructions encoder_, decoder_;
  bool split_ = false;
};

}  // namespace justask::agent
