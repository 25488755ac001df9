// Tests of justask_core: whole-file reads, atomic writes, error messages, the progress bar
// and the bench report.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "justask/core/bench_table.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/progress.h"

namespace fs = std::filesystem;

namespace {

// A fresh, empty folder for the running test under ::testing::TempDir().
fs::path freshTempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("justask_core_" + std::string(info->test_suite_name()) + "_" +
                        info->name() + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Writes a file with plain streams, independently of the code under test.
void writePlain(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
  ASSERT_TRUE(out.good()) << path;
}

// Names of the files in `dir` that look like leftovers of an atomic write.
std::vector<std::string> tmpLeftovers(const fs::path& dir) {
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) left.push_back(name);
  }
  return left;
}

}  // namespace

TEST(FileUtil, ReadFileReturnsWholeContentIncludingBinary) {
  const fs::path dir = freshTempDir();
  const std::string content = std::string("line 1\nline 2\n\0binary\xff", 22);
  writePlain(dir / "a.bin", content);
  EXPECT_EQ(justask::readFile((dir / "a.bin").string()), content);
}

TEST(FileUtil, ReadFileOfEmptyFileIsEmpty) {
  const fs::path dir = freshTempDir();
  writePlain(dir / "empty.txt", "");
  EXPECT_EQ(justask::readFile((dir / "empty.txt").string()), "");
}

TEST(FileUtil, ReadFileMissingThrowsIoErrorNamingPath) {
  const fs::path dir = freshTempDir();
  const std::string path = (dir / "does_not_exist.json").string();
  try {
    justask::readFile(path);
    FAIL() << "expected IoError";
  } catch (const justask::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// The IoError message of `f`, or "" when it does not throw one.
template <typename F>
std::string ioErrorOf(F f) {
  try {
    f();
  } catch (const justask::IoError& e) {
    return e.what();
  }
  return "";
}

TEST(FileUtil, ReadFileRefusesFoldersFifosAndDevicesWithoutBlocking) {
  const fs::path dir = freshTempDir();
  const std::string folder = (dir / "graph.json").string();
  fs::create_directories(folder);
  EXPECT_EQ(ioErrorOf([&] { justask::readFile(folder); }), folder + ": is a folder, expected a file");
  const std::string fifo = (dir / "pipe.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Opening a FIFO for reading would block until a writer comes: refused before opening.
  EXPECT_EQ(ioErrorOf([&] { justask::readFile(fifo); }), fifo + ": is a FIFO, expected a file");
  EXPECT_EQ(ioErrorOf([&] { justask::requireRegularFile("/dev/zero"); }), "/dev/zero: is a device, expected a file");
  // A symlink to a regular file is a file.
  writePlain(dir / "real.txt", "abc");
  fs::create_symlink(dir / "real.txt", dir / "link.txt");
  EXPECT_EQ(justask::readFile((dir / "link.txt").string()), "abc");
}

TEST(FileUtil, AtomicWriteThroughASymlinkKeepsTheLinkAndRefusesDevices) {
  const fs::path dir = freshTempDir();
  fs::create_directories(dir / "big_disk");
  writePlain(dir / "big_disk" / "features.tsv", "old");
  fs::create_symlink(dir / "big_disk" / "features.tsv", dir / "features.tsv");
  justask::writeFileAtomic((dir / "features.tsv").string(), "new");
  EXPECT_TRUE(fs::is_symlink(dir / "features.tsv"));
  EXPECT_EQ(justask::readFile((dir / "big_disk" / "features.tsv").string()), "new");
  EXPECT_TRUE(tmpLeftovers(dir).empty());
  EXPECT_TRUE(tmpLeftovers(dir / "big_disk").empty());
  // A dangling link: the file is created where it points.
  fs::create_symlink(dir / "big_disk" / "later.tsv", dir / "later.tsv");
  justask::writeFileAtomic((dir / "later.tsv").string(), "x");
  EXPECT_TRUE(fs::is_symlink(dir / "later.tsv"));
  EXPECT_EQ(justask::readFile((dir / "big_disk" / "later.tsv").string()), "x");
  // A device node, a FIFO or a folder at the output path is never replaced by a file.
  EXPECT_EQ(ioErrorOf([&] { justask::writeFileAtomic("/dev/null", "x"); }), "/dev/null: is a device, cannot write a file there");
  const std::string fifo = (dir / "out.fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(ioErrorOf([&] { justask::writeFileAtomic(fifo, "x"); }), fifo + ": is a FIFO, cannot write a file there");
  EXPECT_TRUE(fs::is_fifo(fifo));
  fs::create_directories(dir / "out_dir");
  EXPECT_NE(ioErrorOf([&] { justask::writeFileAtomic((dir / "out_dir").string(), "x"); }).find("is a folder"),
            std::string::npos);
  EXPECT_TRUE(fs::is_directory(dir / "out_dir"));
}

TEST(FileUtil, IoErrorIsAJustaskError) {
  const fs::path dir = freshTempDir();
  EXPECT_THROW(justask::readFile((dir / "missing").string()), justask::Error);
}

TEST(FileUtil, WriteFileAtomicCreatesParentFolders) {
  const fs::path dir = freshTempDir();
  const fs::path target = dir / "a" / "b" / "c" / "out.json";
  justask::writeFileAtomic(target.string(), "{\"x\": 1}\n");
  ASSERT_TRUE(fs::is_regular_file(target));
  EXPECT_EQ(justask::readFile(target.string()), "{\"x\": 1}\n");
  EXPECT_TRUE(tmpLeftovers(target.parent_path()).empty());
}

TEST(FileUtil, WriteFileAtomicOverwrites) {
  const fs::path dir = freshTempDir();
  const fs::path target = dir / "out.txt";
  justask::writeFileAtomic(target.string(), "first version, rather long content\n");
  justask::writeFileAtomic(target.string(), "second\n");
  EXPECT_EQ(justask::readFile(target.string()), "second\n");
  justask::writeFileAtomic(target.string(), "");
  EXPECT_EQ(justask::readFile(target.string()), "");
}

TEST(FileUtil, WriteFileAtomicLeavesNoTemporaryFile) {
  const fs::path dir = freshTempDir();
  for (int i = 0; i < 3; ++i) {
    justask::writeFileAtomic((dir / ("f" + std::to_string(i) + ".txt")).string(),
                             std::string(size_t(1000 * (i + 1)), 'x'));
  }
  justask::writeFileAtomic((dir / "f0.txt").string(), "again");
  EXPECT_TRUE(tmpLeftovers(dir).empty()) << ::testing::PrintToString(tmpLeftovers(dir));
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 3u);
}

TEST(FileUtil, WriteFileAtomicThrowsWhenFolderCannotBeCreated) {
  const fs::path dir = freshTempDir();
  // A regular file where a parent folder should be.
  writePlain(dir / "not_a_folder", "I am a file");
  const std::string path = (dir / "not_a_folder" / "sub" / "out.txt").string();
  try {
    justask::writeFileAtomic(path, "content");
    FAIL() << "expected IoError";
  } catch (const justask::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  // The file in the way is untouched and nothing was left behind.
  EXPECT_EQ(justask::readFile((dir / "not_a_folder").string()), "I am a file");
  EXPECT_TRUE(tmpLeftovers(dir).empty());
}

TEST(FileUtil, WriteFileAtomicThrowsWhenParentIsARegularFile) {
  const fs::path dir = freshTempDir();
  writePlain(dir / "plain", "x");
  // The direct parent is a regular file: no folder to create, the open must fail.
  const std::string path = (dir / "plain" / "out.txt").string();
  try {
    justask::writeFileAtomic(path, "content");
    FAIL() << "expected IoError";
  } catch (const justask::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(FileUtil, JoinPathUsesOneSeparator) {
  EXPECT_EQ(justask::joinPath("a", "b.json"), "a/b.json");
  EXPECT_EQ(justask::joinPath("a/", "b.json"), "a/b.json");
  EXPECT_EQ(justask::joinPath("/x/y", "z/w"), "/x/y/z/w");
}

TEST(FileUtilErrors, FormatErrorMessageIsFileWhereWhat) {
  const justask::FormatError e("data/scan_connectivity.json", "viewpoint 3 (abc)",
                               "missing key 'pose'");
  EXPECT_STREQ(e.what(), "data/scan_connectivity.json: viewpoint 3 (abc): missing key 'pose'");
  EXPECT_EQ(e.file(), "data/scan_connectivity.json");
  EXPECT_EQ(e.where(), "viewpoint 3 (abc)");
}

TEST(FileUtilErrors, FormatErrorWithoutWhereIsFileWhat) {
  const justask::FormatError e("scans.txt", "", "no scan ids");
  EXPECT_STREQ(e.what(), "scans.txt: no scan ids");
  EXPECT_EQ(e.where(), "");
}

TEST(FileUtilErrors, ErrorHierarchy) {
  EXPECT_THROW(throw justask::FormatError("f", "w", "x"), justask::Error);
  EXPECT_THROW(throw justask::NotFound("unknown scan"), justask::InvalidArgument);
  EXPECT_THROW(throw justask::InvalidArgument("bad"), justask::Error);
  EXPECT_THROW(throw justask::IoError("io"), std::runtime_error);
}

TEST(FileUtilProgress, ZeroTotalDoesNotCrash) {
  ::testing::internal::CaptureStderr();
  {
    justask::ProgressBar bar("empty job", 0);
    bar.update(0);
    bar.update(0);
    bar.finish();
    bar.finish();  // a second finish is harmless
  }
  {
    justask::ProgressBar bar("unfinished empty job", 0);  // the destructor finishes
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("empty job"), std::string::npos) << err;
  EXPECT_NE(err.find("0/0"), std::string::npos) << err;
}

TEST(FileUtilProgress, DisabledPrintsNothing) {
  ::testing::internal::CaptureStderr();
  {
    justask::ProgressBar bar("quiet", 10, /*enabled=*/false);
    for (size_t i = 0; i <= 10; ++i) bar.update(i);
    bar.finish();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST(FileUtilProgress, QuietScopeSilencesItsBarsAndTicksTheJobBar) {
  // A job's runs spread over ranks: the runs' bars draw nothing and tick the job's own bar,
  // made before the scope, which draws.
  ::testing::internal::CaptureStderr();
  size_t ticks = 0;
  {
    justask::ProgressBar job("whole job", 2);
    {
      justask::QuietProgressBars quiet([&] { job.update(++ticks > 3 ? 1 : 0); });
      justask::ProgressBar run("one run", 4);
      for (size_t i = 0; i <= 4; ++i) run.update(i);
      run.finish();
    }
    justask::ProgressBar after("after the scope", 1);
    after.update(1);
    job.update(2);
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(ticks, 5u);
  EXPECT_EQ(err.find("one run"), std::string::npos) << err;
  EXPECT_NE(err.find("whole job"), std::string::npos) << err;
  EXPECT_NE(err.find("2/2"), std::string::npos) << err;
  EXPECT_NE(err.find("after the scope"), std::string::npos) << err;  // the scope restored drawing
}

TEST(FileUtilProgress, CountsUpToTotal) {
  ::testing::internal::CaptureStderr();
  {
    justask::ProgressBar bar("counting", 20);
    for (size_t i = 0; i <= 20; ++i) bar.update(i);
    bar.finish();
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("counting"), std::string::npos) << err;
  EXPECT_NE(err.find("20/20"), std::string::npos) << err;
}

TEST(FileUtilProgress, MoreDoneThanTotalIsClamped) {
  ::testing::internal::CaptureStderr();
  {
    justask::ProgressBar bar("overshoot", 3);
    bar.update(5);
    bar.finish();
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("5/3"), std::string::npos) << err;
  EXPECT_NE(err.find("[##############################]"), std::string::npos) << err;
}

TEST(FileUtilProgress, ResumedItemsAreCountedButNotInTheRate) {
  ::testing::internal::CaptureStderr();
  {
    justask::ProgressBar bar("resumed", 1000000000);
    bar.resumeAt(999999990);  // finished by an earlier run, an instant before this one
    bar.finish();
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("999999990/1000000000"), std::string::npos) << err;
  EXPECT_NE(err.find("  0.0/s"), std::string::npos) << err;  // not a billion items a second
}

TEST(FileUtilBench, PrintContainsFigureNamesAndSettings) {
  justask::BenchReport r("unit");
  r.setting("graphs", "/data/connectivity");
  r.add("steps/s batch 1", 123456.0, "steps/s", "makeAction + getState");
  r.add("load all graphs", 12.5, "ms");
  r.add("tiny figure", 0.25, "s", "");
  std::ostringstream out;
  r.print(out);
  const std::string text = out.str();
  EXPECT_NE(text.find("bench unit"), std::string::npos) << text;
  EXPECT_NE(text.find("graphs: /data/connectivity"), std::string::npos) << text;
  EXPECT_NE(text.find("steps/s batch 1"), std::string::npos) << text;
  EXPECT_NE(text.find("load all graphs"), std::string::npos) << text;
  EXPECT_NE(text.find("tiny figure"), std::string::npos) << text;
  EXPECT_NE(text.find("123456"), std::string::npos) << text;
  EXPECT_NE(text.find("makeAction + getState"), std::string::npos) << text;
  ASSERT_EQ(r.figures().size(), 3u);
  EXPECT_EQ(r.figures()[1].name, "load all graphs");
  EXPECT_DOUBLE_EQ(r.figures()[1].value, 12.5);
}

TEST(FileUtilBench, WriteJsonIsValidJsonWithFigures) {
  const fs::path dir = freshTempDir();
  justask::BenchReport r("unit");
  r.setting("seed", "7");
  r.add("steps/s batch 1", 1000.5, "steps/s", "note \"quoted\"");
  r.add("load all graphs", 3.25, "ms");
  const fs::path path = dir / "results" / "bench.json";
  r.writeJson(path.string());
  const auto j = nlohmann::json::parse(justask::readFile(path.string()));
  EXPECT_EQ(j.at("bench"), "unit");
  EXPECT_TRUE(j.at("machine").is_string());
  EXPECT_EQ(j.at("settings").at("seed"), "7");
  ASSERT_TRUE(j.at("figures").is_array());
  ASSERT_EQ(j.at("figures").size(), 2u);
  EXPECT_EQ(j["figures"][0].at("name"), "steps/s batch 1");
  EXPECT_DOUBLE_EQ(j["figures"][0].at("value").get<double>(), 1000.5);
  EXPECT_EQ(j["figures"][0].at("unit"), "steps/s");
  EXPECT_EQ(j["figures"][0].at("note"), "note \"quoted\"");
  EXPECT_EQ(j["figures"][1].at("name"), "load all graphs");
  EXPECT_TRUE(tmpLeftovers(path.parent_path()).empty());
}

TEST(FileUtilBench, WriteJsonWithoutFiguresHasEmptyArray) {
  const fs::path dir = freshTempDir();
  justask::BenchReport r("empty");
  const fs::path path = dir / "empty.json";
  r.writeJson(path.string());
  const auto j = nlohmann::json::parse(justask::readFile(path.string()));
  ASSERT_TRUE(j.at("figures").is_array());
  EXPECT_TRUE(j["figures"].empty());
  EXPECT_TRUE(j.at("settings").is_object());
}

TEST(FileUtilBench, MachineDescriptionMentionsCores) {
  EXPECT_NE(justask::machineDescription().find("cores"), std::string::npos);
}
