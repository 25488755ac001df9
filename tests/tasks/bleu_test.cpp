// Corpus BLEU (navgraph/bleu.h).

#include <gtest/gtest.h>

#include <cmath>

#include "justask/tasks/bleu.h"

namespace {

using namespace justask::tasks;

TEST(Bleu, IdenticalIsOneDisjointIsZero) {
  const Sentence s = bleuTokens("Walk past the sofa and turn left into the kitchen.");
  EXPECT_EQ(s.front(), "walk");
  EXPECT_EQ(s.back(), "kitchen");  // the full stop is dropped
  EXPECT_DOUBLE_EQ(corpusBleu({s}, {{s}}), 1.0);
  EXPECT_DOUBLE_EQ(corpusBleu({bleuTokens("go up the stairs now please")}, {{s}}), 0.0);
  EXPECT_DOUBLE_EQ(corpusBleu({}, {}), 0.0);
}

TEST(Bleu, ClippedPrecisionsAndBrevityPenalty) {
  // Hypothesis "the the the the" against "the cat": unigram precision clipped to 1/4; no
  // bigram match -> BLEU-4 is 0, BLEU-1 is 0.25 (no brevity penalty: 4 >= 2).
  EXPECT_DOUBLE_EQ(corpusBleu({{"the", "the", "the", "the"}}, {{{"the", "cat"}}}, 1), 0.25);
  EXPECT_DOUBLE_EQ(corpusBleu({{"the", "the", "the", "the"}}, {{{"the", "cat"}}}), 0.0);
  // A correct but short hypothesis: precision 1, brevity penalty exp(1 - 6/3).
  const Sentence ref = {"turn", "left", "at", "the", "red", "door"};
  EXPECT_NEAR(corpusBleu({{"turn", "left", "at"}}, {{ref}}, 2), std::exp(1.0 - 6.0 / 3.0), 1e-12);
  // The closest reference length is used: with a 3-word reference too, no penalty.
  EXPECT_DOUBLE_EQ(corpusBleu({{"turn", "left", "at"}}, {{ref, {"turn", "left", "here"}}}, 2), 1.0);
  // Counts pool over the corpus: 1/2 and 2/2 unigram matches give BLEU-1 3/4.
  EXPECT_DOUBLE_EQ(corpusBleu({{"a", "b"}, {"c", "d"}}, {{{"a", "x"}}, {{"c", "d"}}}, 1), 0.75);
  EXPECT_THROW(corpusBleu({{"a"}}, {}), std::exception);
}

}  // namespace
