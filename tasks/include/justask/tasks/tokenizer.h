#pragma once
// Instruction tokenizer and vocabulary, matching the EnvDrop / R2R Python code
// (Tokenizer.split_sentence, build_vocab, read_vocab, encode_sentence, decode_sentence).
//
// Text is handled as bytes. ASCII behaves exactly as Python 3; every byte >= 0x80 is taken as
// a word character and is never lower-cased or stripped (Python would lower-case non-ASCII
// letters and treat non-ASCII punctuation and spaces as separators). The R2R data is ASCII.

#include <string>
#include <unordered_map>
#include <vector>

namespace justask::tasks {

/// Splits an instruction into lower-case tokens, as EnvDrop's `Tokenizer.split_sentence`:
/// `re.split(r'(\W+)', s.strip())`, each piece stripped and lower-cased, empty pieces dropped,
/// and a piece made only of ASCII punctuation split into single characters unless it is
/// only full stops ("!?" -> "!", "?"; ".." stays one token; "don't" -> "don", "'", "t").
std::vector<std::string> splitSentence(const std::string& s);

/// A word list with the special tokens `<PAD>`, `<UNK>`, `<EOS>` and `<BOS>`.
/// The index of a word is its position in the list. Immutable once built.
class Vocab {
 public:
  /// Builds a vocabulary from a complete word list (`<BOS>` included; load and buildVocab add
  /// it last). Throws InvalidArgument when a special token is missing, a word is repeated,
  /// empty or contains a line break.
  explicit Vocab(std::vector<std::string> words);

  /// Reads a `train_vocab.txt` style file (one word per line, trailing '\r' removed, a final
  /// empty line ignored) and appends `<BOS>`, as EnvDrop does. Throws IoError when the file
  /// cannot be read and FormatError (file, line, what) for an empty line, a repeated word, a
  /// `<BOS>` entry, or a missing `<PAD>`, `<UNK>` or `<EOS>`.
  static Vocab load(const std::string& path);

  /// Writes the word list without the trailing `<BOS>`, one word per line, atomically, so that
  /// `load` gives the same vocabulary back. Throws InvalidArgument when `<BOS>` is not the last
  /// word (the file could not round-trip) and IoError when writing fails.
  void save(const std::string& path) const;

  /// Number of words, `<BOS>` included.
  int size() const { return static_cast<int>(words_.size()); }
  /// Index of `word`, or the `<UNK>` index when the word is unknown.
  int index(const std::string& word) const;
  /// Word at index `i`. Throws InvalidArgument when `i` is out of range.
  const std::string& word(int i) const;
  /// Whether `word` is in the vocabulary.
  bool contains(const std::string& word) const;
  /// Index of `<PAD>`.
  int padIndex() const { return pad_; }
  /// Index of `<UNK>`.
  int unkIndex() const { return unk_; }
  /// Index of `<EOS>`.
  int eosIndex() const { return eos_; }
  /// Index of `<BOS>`.
  int bosIndex() const { return bos_; }
  /// All words in index order, `<BOS>` included.
  const std::vector<std::string>& words() const { return words_; }

  /// Same words in the same order.
  bool operator==(const Vocab& other) const { return words_ == other.words_; }
  /// Not the same words in the same order.
  bool operator!=(const Vocab& other) const { return !(*this == other); }

 private:
  std::vector<std::string> words_;
  std::unordered_map<std::string, int> index_;
  int pad_ = 0, unk_ = 0, eos_ = 0, bos_ = 0;
};

/// Builds a vocabulary as EnvDrop's `build_vocab`: the tokens of all sentences are counted with
/// splitSentence; words follow `start` in `Counter.most_common()` order (count descending, ties
/// in order of first occurrence) while their count is >= `minCount`, stopping at the first word
/// below it; words already in `start` are not added again; `<BOS>` is appended last. Throws
/// InvalidArgument when `start` lacks `<PAD>`, `<UNK>` or `<EOS>`, or holds `<BOS>` or a
/// repeated word.
Vocab buildVocab(const std::vector<std::string>& sentences, int minCount,
                 std::vector<std::string> start = {"<PAD>", "<UNK>", "<EOS>"});

/// Encodes a sentence as EnvDrop's `encode_sentence`: `<BOS>`, the token indices (`<UNK>` for
/// unknown words), `<EOS>`, padded with `<PAD>` to `maxLength`, or cut to `maxLength` with the
/// last kept id set to `<EOS>`. Always returns `maxLength` ids. A sentence without tokens
/// encodes as `<BOS>`, `<EOS>`, padding (EnvDrop returns None there). Throws InvalidArgument
/// when `maxLength` < 2.
std::vector<int> encodeSentence(const Vocab& vocab, const std::string& s, int maxLength = 80);

/// The words of `ids` joined by single spaces, skipping `<BOS>` and stopping at the first
/// `<EOS>` or `<PAD>`. Throws InvalidArgument for an id outside the vocabulary.
std::string decodeSentence(const Vocab& vocab, const std::vector<int>& ids);

/// Share (0..1) of the tokens of `sentences` that are in the vocabulary, i.e. that do not map
/// to `<UNK>`. Returns 1 when the sentences have no tokens at all.
double vocabCoverage(const Vocab& vocab, const std::vector<std::string>& sentences);

}  // namespace justask::tasks
