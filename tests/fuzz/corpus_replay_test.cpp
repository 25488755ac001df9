// The fuzz harnesses (fuzz/targets.h) on their seed corpora (real files: each loads, except
// those named bad_*) and on every input the fuzzer ever found a problem with
// (fuzz/regressions/<harness>/): each loads or fails with an error naming the input. `make fuzz` runs the same harnesses under libFuzzer.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "justask/core/error.h"
#include "targets.h"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const fs::path kFuzzDir = fs::path(JUSTASK_SOURCE_DIR) / "fuzz";

// Runs every file of `dir`; seeds (`mustLoad`) must load, except those named bad_*.
void replay(const justask::fuzz::Target& t, const fs::path& dir, bool mustLoad, size_t& count) {
  for (const auto& f : filesIn(dir)) {
    const std::string bytes = bytesOf(f);
    SCOPED_TRACE(f.string());
    bool loaded = false;
    EXPECT_NO_THROW(loaded = t.run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
    const bool bad = f.filename().string().rfind("bad_", 0) == 0;
    if (mustLoad) {
      EXPECT_EQ(loaded, !bad) << (bad ? "a bad_ seed loaded" : "a seed was refused");
    }
    ++count;
  }
}

}  // namespace

TEST(FuzzCorpus, EveryHarnessHasASeedCorpusAndNoOtherFolderExists) {
  std::set<std::string> names;
  for (const auto& t : justask::fuzz::targets()) {
    names.insert(t.name);
    EXPECT_FALSE(filesIn(kFuzzDir / "corpus" / t.name).empty()) << "no seed files for harness " << t.name;
  }
  for (const char* kind : {"corpus", "regressions"}) {
    for (const auto& e : fs::directory_iterator(kFuzzDir / kind)) {
      EXPECT_TRUE(names.count(e.path().filename().string())) << e.path() << " is not a harness's folder";
    }
  }
}

TEST(FuzzCorpus, SeedsLoadAndRegressionsFailWithAnErrorNamingTheInput) {
  size_t seeds = 0, regressions = 0;
  for (const auto& t : justask::fuzz::targets()) {
    SCOPED_TRACE(t.name);
    replay(t, kFuzzDir / "corpus" / t.name, true, seeds);
    replay(t, kFuzzDir / "regressions" / t.name, false, regressions);
  }
  EXPECT_GT(seeds, justask::fuzz::targets().size());
  std::printf("replayed %zu seeds and %zu regression inputs\n", seeds, regressions);
}

TEST(FuzzCorpus, TheErrorRuleCanFail) {
  using justask::fuzz::expectNamedError;
  using justask::fuzz::HarnessFailure;
  EXPECT_TRUE(expectNamedError("a.json", [] {}));
  EXPECT_FALSE(expectNamedError("a.json", [] { throw justask::FormatError("a.json", "entry 3", "bad"); }));
  EXPECT_THROW(expectNamedError("a.json", [] { throw justask::InvalidArgument("entry 3: bad"); }), HarnessFailure);
  EXPECT_THROW(expectNamedError("a.json", [] { throw std::out_of_range("vector::at"); }), std::out_of_range);
  EXPECT_EQ(justask::fuzz::findTarget("no such harness"), nullptr);
  ASSERT_NE(justask::fuzz::findTarget("url_path"), nullptr);
}
