// Tests of the appended logs (core/append_log.h) and of the writers under a full disk: a
// torn last line is cut off with a message; a write refused by the file-size limit (EFBIG,
// as on a full disk) leaves the log at a whole record and an atomic write leaves no file.

#include <gtest/gtest.h>
#include <chrono>
#include <thread>
#include <sys/wait.h>

#include <csignal>
#include <filesystem>
#include <functional>
#include <fstream>
#include <string>
#include <sys/resource.h>
#include <unistd.h>

#include "justask/core/append_log.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"

namespace fs = std::filesystem;

namespace {

std::string freshDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "justask_core_" + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void writePlain(const std::string& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

/// A file-size limit for this process while in scope (SIGXFSZ ignored: writes fail with EFBIG).
struct FileSizeLimit {
  rlimit before{};
  void (*handler)(int);
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &before);
    handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit r = before;
    r.rlim_cur = bytes;
    EXPECT_EQ(setrlimit(RLIMIT_FSIZE, &r), 0);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &before);
    std::signal(SIGXFSZ, handler);
  }
};

std::string messageOfIoError(const std::function<void()>& f) {
  try {
    f();
  } catch (const justask::IoError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(AppendLog, TornLastLineIsDroppedWithAMessageAndTheNextRecordStartsClean) {
  const std::string dir = freshDir("append_torn");
  const std::string path = dir + "/log.jsonl";
  writePlain(path, "{\"a\": 1}\n{\"a\": 2}\n{\"a\": 3, \"b");
  ::testing::internal::CaptureStderr();
  const justask::LogRecovery r = justask::recoverAppendedLog(path);
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.droppedBytes, 11u);
  EXPECT_EQ(r.keptBytes, 18u);
  EXPECT_NE(said.find(path + ": dropped a torn last line (11 bytes)"), std::string::npos) << said;
  justask::AppendLog(path).appendLine("{\"a\": 4}");
  EXPECT_EQ(justask::readFile(path), "{\"a\": 1}\n{\"a\": 2}\n{\"a\": 4}\n");

  // A whole log, an empty one, a missing one and one torn inside its only line.
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(justask::recoverAppendedLog(path).droppedBytes, 0u);
  writePlain(dir + "/empty", "");
  EXPECT_EQ(justask::recoverAppendedLog(dir + "/empty").droppedBytes, 0u);
  EXPECT_EQ(justask::recoverAppendedLog(dir + "/missing").droppedBytes, 0u);
  EXPECT_FALSE(fs::exists(dir + "/missing"));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  writePlain(dir + "/one", std::string(10000, 'x'));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(justask::recoverAppendedLog(dir + "/one").droppedBytes, 10000u);
  ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(fs::file_size(dir + "/one"), 0u);
}

TEST(AppendLog, AFullDiskRollsTheRecordBackAndNamesTheFile) {
  const std::string dir = freshDir("append_full");
  const std::string path = dir + "/log.csv";
  justask::AppendLog log(path);
  log.appendLine("iteration,loss");
  log.appendLine("1,0.5");
  const size_t before = fs::file_size(path);
  std::string what;
  {
    FileSizeLimit limit(before + 10);  // the next record fits in part only
    what = messageOfIoError([&] { log.appendLine("2," + std::string(100, '7')); });
  }
  EXPECT_NE(what.find(path + ": cannot append: File too large"), std::string::npos) << what;
  EXPECT_EQ(fs::file_size(path), before) << "the half record was left in the log";
  log.appendLine("2,0.25");  // space is back: the log goes on
  EXPECT_EQ(justask::readFile(path), "iteration,loss\n1,0.5\n2,0.25\n");
}

TEST(AtomicFile, AFullDiskIsAnErrorNamingTheFileAndLeavesNothing) {
  const std::string dir = freshDir("atomic_full");
  const std::string path = dir + "/model.json";
  std::string what;
  {
    FileSizeLimit limit(4096);
    what = messageOfIoError([&] { justask::writeFileAtomic(path, std::string(100000, 'x')); });
  }
  EXPECT_EQ(what.rfind(path + ": write failed: File too large", 0), 0u) << what;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0) << "a temporary file was left";
  // An earlier complete file stays as it was.
  justask::writeFileAtomic(path, "complete\n");
  {
    FileSizeLimit limit(4096);
    what = messageOfIoError([&] { justask::writeFileAtomic(path, std::string(100000, 'y')); });
  }
  EXPECT_NE(what, "no error");
  EXPECT_EQ(justask::readFile(path), "complete\n");
}

TEST(AtomicFile, StaleTemporariesOfDeadWritersAreRemovedOthersKept) {
  const std::string dir = freshDir("atomic_stale");
  // A pid that no process has: past the kernel's pid_max.
  writePlain(dir + "/a.png.tmp.99999999.0", "partial");
  writePlain(dir + "/b.png.tmp." + std::to_string(::getpid()) + ".3", "being written by this process");
  writePlain(dir + "/c.png.tmp.1.0", "pid 1 is alive");
  writePlain(dir + "/d.tmp.txt", "not a temporary name");
  writePlain(dir + "/e.png", "done");
  justask::removeStaleTemporaries(dir);
  EXPECT_FALSE(fs::exists(dir + "/a.png.tmp.99999999.0"));
  EXPECT_TRUE(fs::exists(dir + "/b.png.tmp." + std::to_string(::getpid()) + ".3"));
  EXPECT_TRUE(fs::exists(dir + "/c.png.tmp.1.0"));
  EXPECT_TRUE(fs::exists(dir + "/d.tmp.txt"));
  EXPECT_TRUE(fs::exists(dir + "/e.png"));
  justask::removeStaleTemporaries(dir + "/missing");  // no folder: nothing to do
}

// A killed writer not yet reaped by its parent (a zombie: what a container whose first process
// reaps nothing keeps) is gone too.
TEST(AtomicFile, TemporariesOfAZombieWriterAreRemoved) {
  const std::string dir = freshDir("atomic_zombie");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  for (int k = 0; k < 200; ++k) {  // until the child has exited (a zombie: not reaped yet)
    std::ifstream st("/proc/" + std::to_string(child) + "/stat");
    std::string text;
    std::getline(st, text);
    if (text.find(") Z") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  writePlain(dir + "/a.png.tmp." + std::to_string(child) + ".0", "partial");
  justask::removeStaleTemporaries(dir);
  EXPECT_FALSE(fs::exists(dir + "/a.png.tmp." + std::to_string(child) + ".0"));
  int status = 0;
  ::waitpid(child, &status, 0);
}

TEST(AtomicFile, StaleTemporariesOfOneOutputOnly) {
  const std::string dir = freshDir("atomic_stale_of");
  writePlain(dir + "/f.h5.tmp.99999999.0", "a killed writer's store");
  writePlain(dir + "/f.h5.fingerprint.tmp.99999999.1", "another output's temporary");
  writePlain(dir + "/g.h5.tmp.99999999.2", "another output's temporary");
  writePlain(dir + "/f.h5", "done");
  justask::removeStaleTemporariesOf(dir + "/f.h5");
  EXPECT_FALSE(fs::exists(dir + "/f.h5.tmp.99999999.0"));
  EXPECT_TRUE(fs::exists(dir + "/f.h5.fingerprint.tmp.99999999.1"));
  EXPECT_TRUE(fs::exists(dir + "/g.h5.tmp.99999999.2"));
  EXPECT_TRUE(fs::exists(dir + "/f.h5"));
  justask::removeStaleTemporariesOf("no_such_folder/f.h5");
}
