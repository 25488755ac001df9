#include "justask/tasks/bleu.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>

#include "justask/core/error.h"
#include "justask/tasks/tokenizer.h"

namespace justask::tasks {

namespace {

std::map<Sentence, int> ngramCounts(const Sentence& s, int n) {
  std::map<Sentence, int> c;
  for (size_t i = 0; i + size_t(n) <= s.size(); ++i) ++c[Sentence(s.begin() + long(i), s.begin() + long(i) + n)];
  return c;
}

}  // namespace

double corpusBleu(const std::vector<Sentence>& hyps, const std::vector<std::vector<Sentence>>& refs, int maxN) {
  if (hyps.size() != refs.size()) {
    throw InvalidArgument("BLEU: " + std::to_string(hyps.size()) + " hypotheses but " + std::to_string(refs.size()) +
                          " reference lists");
  }
  if (maxN < 1) throw InvalidArgument("BLEU: maxN must be >= 1");
  std::vector<double> matched(size_t(maxN), 0.0), total(size_t(maxN), 0.0);
  double hypLength = 0, refLength = 0;
  for (size_t k = 0; k < hyps.size(); ++k) {
    const Sentence& h = hyps[k];
    if (refs[k].empty()) throw InvalidArgument("BLEU: hypothesis " + std::to_string(k) + " has no reference");
    hypLength += double(h.size());
    // The reference length closest to the hypothesis (the shorter one on a tie).
    size_t best = refs[k].front().size();
    for (const auto& r : refs[k]) {
      const long d = std::labs(long(r.size()) - long(h.size())), bd = std::labs(long(best) - long(h.size()));
      if (d < bd || (d == bd && r.size() < best)) best = r.size();
    }
    refLength += double(best);
    for (int n = 1; n <= maxN; ++n) {
      std::map<Sentence, int> maxRef;
      for (const auto& r : refs[k]) {
        for (const auto& [g, c] : ngramCounts(r, n)) maxRef[g] = std::max(maxRef[g], c);
      }
      for (const auto& [g, c] : ngramCounts(h, n)) {
        auto it = maxRef.find(g);
        matched[size_t(n - 1)] += std::min(c, it == maxRef.end() ? 0 : it->second);
        total[size_t(n - 1)] += c;
      }
    }
  }
  if (hypLength == 0) return 0.0;
  double logPrecision = 0;
  for (int n = 0; n < maxN; ++n) {
    if (matched[size_t(n)] == 0 || total[size_t(n)] == 0) return 0.0;
    logPrecision += std::log(matched[size_t(n)] / total[size_t(n)]) / maxN;
  }
  const double brevity = hypLength < refLength ? std::exp(1.0 - refLength / hypLength) : 1.0;
  return brevity * std::exp(logPrecision);
}

Sentence bleuTokens(const std::string& text) {
  Sentence out;
  for (auto w : splitSentence(text)) {
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (!w.empty() && std::isalnum(static_cast<unsigned char>(w[0]))) out.push_back(w);
  }
  return out;
}

}  // namespace justask::tasks
