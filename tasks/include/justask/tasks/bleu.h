#pragma once
// Corpus BLEU (Papineni et al. 2002) as the speaker papers report it: modified n-gram
// precisions up to 4 pooled over the corpus, multiple references per hypothesis, the
// brevity penalty against the reference length closest to each hypothesis, no smoothing.

#include <string>
#include <vector>

namespace justask::tasks {

using Sentence = std::vector<std::string>;

/// BLEU-maxN in [0, 1] of `hypotheses` against `references` (one list per hypothesis).
/// 0 when some n-gram order has no match or the corpus is empty.
double corpusBleu(const std::vector<Sentence>& hypotheses, const std::vector<std::vector<Sentence>>& references,
                  int maxN = 4);

/// Lower-cased words of an instruction (the tokenizer's split, punctuation dropped).
Sentence bleuTokens(const std::string& text);

}  // namespace justask::tasks
