#include "justask/tasks/tokenizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "test_util.h"

namespace {

using justask::tasks::buildVocab;
using justask::tasks::decodeSentence;
using justask::tasks::encodeSentence;
using justask::tasks::splitSentence;
using justask::tasks::Vocab;
using justask::tasks::vocabCoverage;
using Tokens = std::vector<std::string>;

std::string tempPath(const std::string& name) {
  return justask::joinPath(::testing::TempDir(), "justask_tokenizer_test_" + name);
}

std::string writeTemp(const std::string& name, const std::string& content) {
  const std::string path = tempPath(name);
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

/// Message of the exception `fn` throws as E; fails the test when it throws nothing.
template <typename E, typename Fn>
std::string messageOf(Fn fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception thrown";
  return "";
}

Vocab smallVocab() {
  return Vocab({"<PAD>", "<UNK>", "<EOS>", "walk", "to", "the", "door", ".", "<BOS>"});
}

// ---- splitSentence (expected values produced by EnvDrop's Python split_sentence) ----

TEST(Tokenizer, SplitsWordsAndPunctuation) {
  EXPECT_EQ(splitSentence("Walk past the table, then turn left."),
            (Tokens{"walk", "past", "the", "table", ",", "then", "turn", "left", "."}));
}

TEST(Tokenizer, SplitsApostrophe) {
  EXPECT_EQ(splitSentence("don't"), (Tokens{"don", "'", "t"}));
  EXPECT_EQ(splitSentence(" ' "), (Tokens{"'"}));
}

TEST(Tokenizer, BreaksUpPunctuationRunsButKeepsFullStops) {
  EXPECT_EQ(splitSentence("wait!?"), (Tokens{"wait", "!", "?"}));
  EXPECT_EQ(splitSentence("Stop!!"), (Tokens{"stop", "!", "!"}));
  EXPECT_EQ(splitSentence("go up the stairs.."), (Tokens{"go", "up", "the", "stairs", ".."}));
  EXPECT_EQ(splitSentence("left...right"), (Tokens{"left", "...", "right"}));
  EXPECT_EQ(splitSentence("room(s)"), (Tokens{"room", "(", "s", ")"}));
  EXPECT_EQ(splitSentence("x - y"), (Tokens{"x", "-", "y"}));
}

TEST(Tokenizer, KeepsSeparatorsWithInnerSpacesWhole) {
  // As in Python: ". ," is one \W+ piece that is not all punctuation (it holds a space).
  EXPECT_EQ(splitSentence("a . , b"), (Tokens{"a", ". ,", "b"}));
  EXPECT_EQ(splitSentence("stairs... ,"), (Tokens{"stairs", "... ,"}));
}

TEST(Tokenizer, UnderscoreIsAWordCharacterAndPunctuation) {
  EXPECT_EQ(splitSentence("a_b"), (Tokens{"a_b"}));
  EXPECT_EQ(splitSentence("go __ now"), (Tokens{"go", "_", "_", "now"}));
}

TEST(Tokenizer, LowerCasesMixedCase) {
  EXPECT_EQ(splitSentence("Turn LEFT At The Door"), (Tokens{"turn", "left", "at", "the", "door"}));
  EXPECT_EQ(splitSentence("the 2nd Door"), (Tokens{"the", "2nd", "door"}));
}

TEST(Tokenizer, StripsWhitespaceTabsAndNewlines) {
  EXPECT_EQ(splitSentence("  \t walk\n forward \n\t "), (Tokens{"walk", "forward"}));
  EXPECT_EQ(splitSentence("A\tB\nC"), (Tokens{"a", "b", "c"}));
  EXPECT_EQ(splitSentence("\x1c" "ab\x1f"), (Tokens{"ab"}));
  EXPECT_TRUE(splitSentence("").empty());
  EXPECT_TRUE(splitSentence(" \t\n ").empty());
}

TEST(Tokenizer, TreatsNonAsciiBytesAsWordCharacters) {
  EXPECT_EQ(splitSentence("caf\xc3\xa9, ok"), (Tokens{"caf\xc3\xa9", ",", "ok"}));
}

// ---- Vocab ----

TEST(Tokenizer, VocabIndices) {
  const Vocab v = smallVocab();
  EXPECT_EQ(v.size(), 9);
  EXPECT_EQ(v.padIndex(), 0);
  EXPECT_EQ(v.unkIndex(), 1);
  EXPECT_EQ(v.eosIndex(), 2);
  EXPECT_EQ(v.bosIndex(), 8);
  EXPECT_EQ(v.index("door"), 6);
  EXPECT_EQ(v.index("kitchen"), v.unkIndex());
  EXPECT_TRUE(v.contains("walk"));
  EXPECT_FALSE(v.contains("kitchen"));
  EXPECT_EQ(v.word(3), "walk");
  EXPECT_THROW(v.word(9), justask::InvalidArgument);
  EXPECT_THROW(v.word(-1), justask::InvalidArgument);
}

TEST(Tokenizer, VocabConstructorRejectsBadWordLists) {
  EXPECT_THROW(Vocab({"<PAD>", "<UNK>", "<EOS>"}), justask::InvalidArgument);  // no <BOS>
  EXPECT_THROW(Vocab({"<PAD>", "<EOS>", "<BOS>"}), justask::InvalidArgument);  // no <UNK>
  EXPECT_THROW(Vocab({"<PAD>", "<UNK>", "<EOS>", "a", "a", "<BOS>"}), justask::InvalidArgument);
  EXPECT_THROW(Vocab({"<PAD>", "<UNK>", "<EOS>", "", "<BOS>"}), justask::InvalidArgument);
  EXPECT_THROW(Vocab({"<PAD>", "<UNK>", "<EOS>", "a\nb", "<BOS>"}), justask::InvalidArgument);
}

TEST(Tokenizer, LoadAppendsBos) {
  const std::string path = writeTemp("load.txt", "<PAD>\r\n<UNK>\r\n<EOS>\r\nthe\r\n");
  const Vocab v = Vocab::load(path);
  EXPECT_EQ(v.words(), (Tokens{"<PAD>", "<UNK>", "<EOS>", "the", "<BOS>"}));
  EXPECT_EQ(v.bosIndex(), 4);
  // No final newline is fine too.
  EXPECT_EQ(Vocab::load(writeTemp("nonl.txt", "<PAD>\n<UNK>\n<EOS>\nthe")), v);
}

TEST(Tokenizer, LoadMissingFileIsIoError) {
  const std::string path = tempPath("does_not_exist.txt");
  const std::string msg = messageOf<justask::IoError>([&] { Vocab::load(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
}

TEST(Tokenizer, LoadMissingTokenNamesIt) {
  const std::string path = writeTemp("nounk.txt", "<PAD>\n<EOS>\nthe\n");
  const std::string msg = messageOf<justask::FormatError>([&] { Vocab::load(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("<UNK>"), std::string::npos) << msg;
}

TEST(Tokenizer, LoadDuplicateWordNamesLine) {
  const std::string path = writeTemp("dup.txt", "<PAD>\n<UNK>\n<EOS>\nthe\nleft\nthe\n");
  const std::string msg = messageOf<justask::FormatError>([&] { Vocab::load(path); });
  EXPECT_NE(msg.find(path + ": line 6: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("'the'"), std::string::npos) << msg;
}

TEST(Tokenizer, LoadRejectsEmptyLineAndBos) {
  EXPECT_THROW(Vocab::load(writeTemp("empty.txt", "<PAD>\n\n<UNK>\n<EOS>\n")),
               justask::FormatError);
  EXPECT_THROW(Vocab::load(writeTemp("bos.txt", "<PAD>\n<UNK>\n<EOS>\n<BOS>\n")),
               justask::FormatError);
}

TEST(Tokenizer, SaveLoadRoundTrip) {
  const Vocab v = smallVocab();
  const std::string path = tempPath("roundtrip.txt");
  v.save(path);
  EXPECT_EQ(justask::readFile(path), "<PAD>\n<UNK>\n<EOS>\nwalk\nto\nthe\ndoor\n.\n");
  const Vocab back = Vocab::load(path);
  EXPECT_EQ(back.words(), v.words());
  EXPECT_EQ(back.bosIndex(), v.bosIndex());
  // A vocab whose <BOS> is not last would not round-trip.
  EXPECT_THROW(Vocab({"<PAD>", "<UNK>", "<BOS>", "<EOS>"}).save(path), justask::InvalidArgument);
}

// ---- buildVocab ----

TEST(Tokenizer, BuildVocabOrdersByCountThenFirstOccurrence) {
  const std::vector<std::string> sentences = {"b a c", "c a d", "a d e", "e e"};
  // counts: a 3, e 3, c 2, d 2, b 1; ties in first-occurrence order (a before e, c before d).
  const Vocab v = buildVocab(sentences, 2);
  EXPECT_EQ(v.words(), (Tokens{"<PAD>", "<UNK>", "<EOS>", "a", "e", "c", "d", "<BOS>"}));
  EXPECT_EQ(buildVocab(sentences, 1).size(), 3 + 5 + 1);
  EXPECT_EQ(buildVocab(sentences, 4).words(), (Tokens{"<PAD>", "<UNK>", "<EOS>", "<BOS>"}));
}

TEST(Tokenizer, BuildVocabSkipsStartWords) {
  const Vocab v = buildVocab({"a b a b a"}, 1, {"<PAD>", "<UNK>", "<EOS>", "a"});
  EXPECT_EQ(v.words(), (Tokens{"<PAD>", "<UNK>", "<EOS>", "a", "b", "<BOS>"}));
  EXPECT_THROW(buildVocab({"a"}, 1, {"<PAD>", "<UNK>"}), justask::InvalidArgument);
  EXPECT_THROW(buildVocab({"a"}, 1, {"<PAD>", "<UNK>", "<EOS>", "<BOS>"}),
               justask::InvalidArgument);
}

// ---- encode / decode ----

TEST(Tokenizer, EncodePadsToMaxLength) {
  const Vocab v = smallVocab();
  const std::vector<int> ids = encodeSentence(v, "Walk to the door.");
  ASSERT_EQ(ids.size(), 80u);
  const std::vector<int> head = {8, 3, 4, 5, 6, 7, 2};
  EXPECT_EQ(std::vector<int>(ids.begin(), ids.begin() + 7), head);
  for (size_t i = 7; i < ids.size(); ++i) EXPECT_EQ(ids[i], v.padIndex()) << i;
}

TEST(Tokenizer, EncodeUnknownWordIsUnk) {
  const Vocab v = smallVocab();
  EXPECT_EQ(encodeSentence(v, "walk to the kitchen", 7),
            (std::vector<int>{8, 3, 4, 5, v.unkIndex(), 2, 0}));
}

TEST(Tokenizer, EncodeTruncatesKeepingEos) {
  const Vocab v = smallVocab();
  // 1 + 5 + 1 = 7 ids: exactly 7 is unchanged, 5 is cut with <EOS> last.
  EXPECT_EQ(encodeSentence(v, "walk to the door .", 7), (std::vector<int>{8, 3, 4, 5, 6, 7, 2}));
  EXPECT_EQ(encodeSentence(v, "walk to the door .", 5), (std::vector<int>{8, 3, 4, 5, 2}));
  EXPECT_EQ(encodeSentence(v, "walk to the door .", 2), (std::vector<int>{8, 2}));
  EXPECT_THROW(encodeSentence(v, "walk", 1), justask::InvalidArgument);
}

TEST(Tokenizer, EncodeEmptySentence) {
  const Vocab v = smallVocab();
  EXPECT_EQ(encodeSentence(v, "  ", 4), (std::vector<int>{8, 2, 0, 0}));
}

TEST(Tokenizer, DecodeIsInverseOfEncode) {
  const Vocab v = smallVocab();
  EXPECT_EQ(decodeSentence(v, encodeSentence(v, "Walk to the door.")), "walk to the door .");
  EXPECT_EQ(decodeSentence(v, encodeSentence(v, "walk to the kitchen")), "walk to the <UNK>");
  EXPECT_EQ(decodeSentence(v, {3, 4, v.padIndex(), 5}), "walk to");
  EXPECT_EQ(decodeSentence(v, {}), "");
  EXPECT_THROW(decodeSentence(v, {3, 42}), justask::InvalidArgument);
}

TEST(Tokenizer, Coverage) {
  const Vocab v = smallVocab();
  EXPECT_DOUBLE_EQ(vocabCoverage(v, {"walk to the door", "walk to the kitchen"}), 7.0 / 8.0);
  EXPECT_DOUBLE_EQ(vocabCoverage(v, {}), 1.0);
}

// ---- real R2R data ----

TEST(Tokenizer, R2RTrainVocab) {
  const std::string dir = justask::testing::r2rDir() + "/";
  const std::string vocabPath = dir + "train_vocab.txt";
  const std::string trainPath = dir + "R2R_train.json";
  if (!std::filesystem::exists(vocabPath) || !std::filesystem::exists(trainPath)) {
    GTEST_SKIP() << "shared data not found: " << vocabPath;
  }
  const Vocab fileVocab = Vocab::load(vocabPath);  // 991 lines
  EXPECT_EQ(fileVocab.size(), 992);
  EXPECT_EQ(fileVocab.bosIndex(), 991);
  EXPECT_EQ(fileVocab.padIndex(), 0);
  EXPECT_EQ(fileVocab.unkIndex(), 1);
  EXPECT_EQ(fileVocab.eosIndex(), 2);

  const nlohmann::json train = nlohmann::json::parse(justask::readFile(trainPath));
  std::vector<std::string> instructions;
  for (const auto& item : train) {
    for (const auto& instr : item.at("instructions")) instructions.push_back(instr.get<std::string>());
  }
  ASSERT_FALSE(instructions.empty());

  // EnvDrop's build_vocab(splits=['train'], min_count=5) reproduces the published file
  // exactly, order included (Python 3 Counter.most_common: ties in first-occurrence order).
  const Vocab rebuilt = buildVocab(instructions, 5);
  const auto& a = rebuilt.words();
  const auto& b = fileVocab.words();
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i] != b[i]) {
      ADD_FAILURE() << "first difference at index " << i << ": rebuilt '" << a[i] << "', file '"
                    << b[i] << "'";
      break;
    }
  }
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(rebuilt == fileVocab);

  // Every training token that made the vocab is covered; the rest are the rare words.
  const double coverage = vocabCoverage(fileVocab, instructions);
  EXPECT_GT(coverage, 0.99);
  EXPECT_LT(coverage, 1.0);
}

}  // namespace
