#include "justask/tasks/tokenizer.h"

#include <algorithm>
#include <cstring>
#include <unordered_set>
#include <utility>

#include "justask/core/error.h"
#include "justask/core/file_util.h"

namespace justask::tasks {

namespace {

const char* const kPad = "<PAD>";
const char* const kUnk = "<UNK>";
const char* const kEos = "<EOS>";
const char* const kBos = "<BOS>";

/// Python's `\w` on str, for ASCII; every byte >= 0x80 counts as a word character.
bool isWordByte(unsigned char c) {
  return c >= 0x80 || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
         c == '_';
}

/// Python's `str.isspace()` for ASCII (includes the separators 0x1c-0x1f).
bool isSpaceByte(unsigned char c) {
  return c == ' ' || (c >= '\t' && c <= '\r') || (c >= 0x1c && c <= 0x1f);
}

/// Python's `string.punctuation`.
bool isPunctByte(unsigned char c) {
  return c != 0 && c < 0x80 && std::strchr("!\"#$%&'()*+,-./:;<=>?@[\\]^_`{|}~", c) != nullptr;
}

/// Python's `str.strip()` (ASCII whitespace only).
std::string strip(const std::string& s, size_t begin, size_t end) {
  while (begin < end && isSpaceByte(static_cast<unsigned char>(s[begin]))) ++begin;
  while (end > begin && isSpaceByte(static_cast<unsigned char>(s[end - 1]))) --end;
  return s.substr(begin, end - begin);
}

/// Appends one piece of `re.split` to `out` with EnvDrop's punctuation rule.
void addPiece(const std::string& s, size_t begin, size_t end, std::vector<std::string>& out) {
  std::string piece = strip(s, begin, end);
  if (piece.empty()) return;
  bool allPunct = true, allDots = true;
  for (char& ch : piece) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 'A' && c <= 'Z') ch = static_cast<char>(c - 'A' + 'a');
    if (!isPunctByte(c)) allPunct = false;
    if (c != '.') allDots = false;
  }
  if (allPunct && !allDots) {
    for (char ch : piece) out.emplace_back(1, ch);
  } else {
    out.push_back(std::move(piece));
  }
}

void checkWord(const std::string& w) {
  if (w.empty()) throw InvalidArgument("vocab: empty word");
  if (w.find_first_of("\r\n") != std::string::npos)
    throw InvalidArgument("vocab: word contains a line break: '" + w + "'");
}

}  // namespace

std::vector<std::string> splitSentence(const std::string& s) {
  std::vector<std::string> out;
  // s.strip() first, then alternate runs of word and non-word characters.
  size_t begin = 0, end = s.size();
  while (begin < end && isSpaceByte(static_cast<unsigned char>(s[begin]))) ++begin;
  while (end > begin && isSpaceByte(static_cast<unsigned char>(s[end - 1]))) --end;
  size_t i = begin;
  while (i < end) {
    const bool word = isWordByte(static_cast<unsigned char>(s[i]));
    size_t j = i + 1;
    while (j < end && isWordByte(static_cast<unsigned char>(s[j])) == word) ++j;
    addPiece(s, i, j, out);
    i = j;
  }
  return out;
}

// ---- Vocab ----

Vocab::Vocab(std::vector<std::string> words) : words_(std::move(words)) {
  index_.reserve(words_.size());
  for (size_t i = 0; i < words_.size(); ++i) {
    checkWord(words_[i]);
    if (!index_.emplace(words_[i], static_cast<int>(i)).second)
      throw InvalidArgument("vocab: repeated word '" + words_[i] + "' at index " +
                            std::to_string(i));
  }
  auto find = [this](const char* token) {
    auto it = index_.find(token);
    if (it == index_.end()) throw InvalidArgument(std::string("vocab: missing ") + token);
    return it->second;
  };
  pad_ = find(kPad);
  unk_ = find(kUnk);
  eos_ = find(kEos);
  bos_ = find(kBos);
}

Vocab Vocab::load(const std::string& path) {
  const std::string text = readFile(path);
  std::vector<std::string> words;
  std::unordered_map<std::string, int> firstLine;
  size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    ++line;
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string w = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (!w.empty() && w.back() == '\r') w.pop_back();
    const std::string where = "line " + std::to_string(line);
    if (w.empty()) throw FormatError(path, where, "empty word");
    if (w.find('\r') != std::string::npos) throw FormatError(path, where, "stray carriage return");
    if (w == kBos) throw FormatError(path, where, "<BOS> must not be listed (the loader adds it)");
    auto [it, added] = firstLine.emplace(w, line);
    if (!added)
      throw FormatError(path, where,
                        "duplicate word '" + w + "' (first on line " + std::to_string(it->second) +
                            ")");
    words.push_back(std::move(w));
  }
  for (const char* token : {kPad, kUnk, kEos}) {
    if (!firstLine.count(token))
      throw FormatError(path, "", std::string("missing required token ") + token);
  }
  words.emplace_back(kBos);
  return Vocab(std::move(words));
}

void Vocab::save(const std::string& path) const {
  if (bos_ != size() - 1)
    throw InvalidArgument(path + ": cannot save a vocab whose <BOS> is not the last word");
  std::string content;
  for (int i = 0; i < bos_; ++i) {
    content += words_[i];
    content += '\n';
  }
  writeFileAtomic(path, content);
}

int Vocab::index(const std::string& word) const {
  auto it = index_.find(word);
  return it == index_.end() ? unk_ : it->second;
}

const std::string& Vocab::word(int i) const {
  if (i < 0 || i >= size())
    throw InvalidArgument("vocab: index " + std::to_string(i) + " out of range [0, " +
                          std::to_string(size()) + ")");
  return words_[i];
}

bool Vocab::contains(const std::string& word) const { return index_.count(word) != 0; }

// ---- building, encoding ----

Vocab buildVocab(const std::vector<std::string>& sentences, int minCount,
                 std::vector<std::string> start) {
  // Counts in order of first occurrence, so that a stable sort gives most_common()'s order.
  std::vector<std::pair<std::string, long long>> counts;
  std::unordered_map<std::string, size_t> slot;
  for (const std::string& s : sentences) {
    for (std::string& tok : splitSentence(s)) {
      auto it = slot.find(tok);
      if (it == slot.end()) {
        slot.emplace(tok, counts.size());
        counts.emplace_back(std::move(tok), 1);
      } else {
        ++counts[it->second].second;
      }
    }
  }
  std::stable_sort(counts.begin(), counts.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });

  if (std::find(start.begin(), start.end(), kBos) != start.end())
    throw InvalidArgument("buildVocab: start must not hold <BOS> (it is added last)");
  std::vector<std::string> words = std::move(start);
  const std::unordered_set<std::string> present(words.begin(), words.end());
  for (auto& [w, n] : counts) {
    if (n < minCount) break;
    if (present.count(w)) continue;
    words.push_back(w);
  }
  words.emplace_back(kBos);
  return Vocab(std::move(words));
}

std::vector<int> encodeSentence(const Vocab& vocab, const std::string& s, int maxLength) {
  if (maxLength < 2)
    throw InvalidArgument("encodeSentence: maxLength must be at least 2, got " +
                          std::to_string(maxLength));
  const std::vector<std::string> tokens = splitSentence(s);
  std::vector<int> ids;
  ids.reserve(std::max(static_cast<size_t>(maxLength), tokens.size() + 2));
  ids.push_back(vocab.bosIndex());
  for (const std::string& t : tokens) ids.push_back(vocab.index(t));
  ids.push_back(vocab.eosIndex());
  const auto n = static_cast<size_t>(maxLength);
  if (ids.size() < n) {
    ids.resize(n, vocab.padIndex());
  } else if (ids.size() > n) {
    ids.resize(n);
    ids.back() = vocab.eosIndex();
  }
  return ids;
}

std::string decodeSentence(const Vocab& vocab, const std::vector<int>& ids) {
  std::string out;
  for (int id : ids) {
    const std::string& w = vocab.word(id);  // throws for an id outside the vocabulary
    if (id == vocab.eosIndex() || id == vocab.padIndex()) break;
    if (id == vocab.bosIndex()) continue;
    if (!out.empty()) out += ' ';
    out += w;
  }
  return out;
}

double vocabCoverage(const Vocab& vocab, const std::vector<std::string>& sentences) {
  long long total = 0, known = 0;
  for (const std::string& s : sentences) {
    for (const std::string& t : splitSentence(s)) {
      ++total;
      if (vocab.contains(t)) ++known;
    }
  }
  return total == 0 ? 1.0 : static_cast<double>(known) / static_cast<double>(total);
}

}  // namespace justask::tasks
