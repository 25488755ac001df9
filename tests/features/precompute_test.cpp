// Feature precompute over a small procedural dataset with a tiny ONNX model (written with
// Debian's python3-onnx): interrupted (stop after N viewpoints, a torn record, kill -9) and
// resumed runs give the same bytes as one straight run; bad input is refused clearly.
#include "justask/features/precompute.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/tasks/dataset.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using namespace justask::features;
using justask::readFile;

// Conv 3 -> 8 (4x4, stride 4) + ReLU + GlobalAveragePool + Flatten over x [N, 3, 32, 32].
const char* kMakeModel = R"PY(
import sys
import numpy as np
import onnx
from onnx import helper, TensorProto, numpy_helper
x = helper.make_tensor_value_info("x", TensorProto.FLOAT, ["N", 3, 32, 32])
y = helper.make_tensor_value_info("y", TensorProto.FLOAT, ["N", 8])
rs = np.random.RandomState(0)
w = numpy_helper.from_array(rs.randn(8, 3, 4, 4).astype(np.float32) * 0.3, "w")
b = numpy_helper.from_array(rs.randn(8).astype(np.float32) * 0.1, "b")
g = helper.make_graph([helper.make_node("Conv", ["x", "w", "b"], ["c"], kernel_shape=[4, 4], strides=[4, 4]),
                       helper.make_node("Relu", ["c"], ["r"]),
                       helper.make_node("GlobalAveragePool", ["r"], ["p"]),
                       helper.make_node("Flatten", ["p"], ["y"], axis=1)], "tiny", [x], [y], initializer=[w, b])
m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 11)])
m.ir_version = 7
onnx.checker.check_model(m)
onnx.save(m, sys.argv[1])
)PY";

struct Fixture {
  bool ok = false;
  std::string why, dir, dataset, model, scan;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture r;
    if (std::system("/usr/bin/python3 -c 'import onnx, numpy' > /dev/null 2>&1") != 0) {
      r.why = "Debian's python3-onnx (/usr/bin/python3 -c 'import onnx') is not available";
      return r;
    }
    r.dir = justask::testing::freshDir("precompute_" + std::to_string(::getpid()));
    std::ofstream(r.dir + "/make_model.py") << kMakeModel;
    r.model = r.dir + "/tiny.onnx";
    if (std::system(("/usr/bin/python3 '" + r.dir + "/make_model.py' '" + r.model + "'").c_str()) != 0) {
      r.why = "writing the test model failed";
      return r;
    }
    // Preprocessing of the tiny model, as a sidecar: resize the shorter side to 32, crop 32.
    std::ofstream(r.dir + "/tiny.json") << R"({"preprocess": {"resize": 32, "crop": 32}})";
    justask::tasks::DatasetOptions o;
    o.out = r.dataset = r.dir + "/dataset";
    o.trainHouses = 2;
    o.unseenHouses = 2;
    o.pathsPerHouse = 2;
    o.progress = false;
    justask::tasks::generateDataset(o);
    r.scan = datasetSplitScans(r.dataset, "val_unseen").at(0);
    r.ok = true;
    return r;
  }();
  return f;
}

#define REQUIRE_FIXTURE()                                                    \
  do {                                                                       \
    if (!fixture().ok) GTEST_SKIP() << fixture().why << " (test skipped)";   \
  } while (0)

PrecomputeOptions smallRun(const std::string& out) {
  PrecomputeOptions o;
  o.dataset = fixture().dataset;
  o.model = fixture().model;
  o.out = out;
  o.scans = {fixture().scan};
  o.width = 64;
  o.height = 48;
  o.progress = false;
  return o;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

TEST(FeaturesPrecompute, ResumedRunGivesTheSameBytes) {
  REQUIRE_FIXTURE();
  const std::string dir = justask::testing::freshDir("precompute_resume");
  // One straight run.
  const PrecomputeResult full = precomputeFeatures(smallRun(dir + "/full.tsv"));
  ASSERT_TRUE(full.complete);
  EXPECT_EQ(full.dim, 8);
  EXPECT_GT(full.viewpoints, 5u);
  EXPECT_EQ(full.computed, full.viewpoints);
  EXPECT_FALSE(fs::exists(workLogPath(dir + "/full.tsv")));
  const FeatureStore store = loadFeatureStore(dir + "/full.tsv");
  EXPECT_EQ(store.size(), full.viewpoints);
  EXPECT_EQ(store.entries().begin()->second.imageW, 64);

  // Stopped after 3 viewpoints, then a torn record appended (a kill in the middle of a write).
  PrecomputeOptions o = smallRun(dir + "/resumed.tsv");
  o.stopAfter = 3;
  const PrecomputeResult part = precomputeFeatures(o);
  EXPECT_FALSE(part.complete);
  EXPECT_EQ(part.computed, 3u);
  EXPECT_FALSE(fs::exists(dir + "/resumed.tsv"));
  const std::string log = workLogPath(dir + "/resumed.tsv");
  ASSERT_TRUE(fs::exists(log));
  const std::string bytes = readFile(log);
  // Cut the third record in half: it is dropped and computed again.
  fs::resize_file(log, bytes.size() - 500);
  o.stopAfter = 2;
  const PrecomputeResult part2 = precomputeFeatures(o);
  EXPECT_EQ(part2.resumed, 2u);
  EXPECT_GT(part2.droppedBytes, 0u);
  o.stopAfter = 0;
  const PrecomputeResult rest = precomputeFeatures(o);
  ASSERT_TRUE(rest.complete);
  EXPECT_EQ(rest.resumed, 4u);
  EXPECT_EQ(rest.computed, full.viewpoints - 4);
  EXPECT_FALSE(fs::exists(log));
  EXPECT_EQ(readFile(dir + "/resumed.tsv"), readFile(dir + "/full.tsv"));

  // A rerun of a finished job does nothing.
  EXPECT_TRUE(precomputeFeatures(o).alreadyDone);
}

TEST(FeaturesPrecompute, Hdf5IsDeterministic) {
  REQUIRE_FIXTURE();
  const std::string dir = justask::testing::freshDir("precompute_h5");
  ASSERT_TRUE(precomputeFeatures(smallRun(dir + "/a.h5")).complete);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // HDF5 would record times in seconds
  PrecomputeOptions o = smallRun(dir + "/b.h5");
  o.stopAfter = 4;
  precomputeFeatures(o);
  // A run killed while it wrote the store (pid past the kernel's pid_max: a dead writer).
  justask::writeFileAtomic(dir + "/b.h5.tmp.99999999.0", "a half-written store");
  o.stopAfter = 0;
  ASSERT_TRUE(precomputeFeatures(o).complete);
  EXPECT_FALSE(fs::exists(dir + "/b.h5.tmp.99999999.0"));
  EXPECT_TRUE(readFile(dir + "/a.h5") == readFile(dir + "/b.h5"));
  const FeatureStore a = loadFeatureStore(dir + "/a.h5");
  EXPECT_EQ(a.dim(), 8);
}

TEST(FeaturesPrecompute, FinishedStoreIsReusedOnlyForTheSameModelAndSettings) {
  REQUIRE_FIXTURE();
  const std::string dir = justask::testing::freshDir("precompute_stale");
  const std::string out = dir + "/s.tsv";
  const PrecomputeResult first = precomputeFeatures(smallRun(out));
  ASSERT_TRUE(first.complete);
  ASSERT_TRUE(fs::exists(fingerprintPath(out)));
  const std::string made = readFile(out);
  EXPECT_TRUE(precomputeFeatures(smallRun(out)).alreadyDone);

  // Other settings (the same shape of features): refused, the store left as it was.
  PrecomputeOptions other = smallRun(out);
  other.width = 32;
  other.height = 24;
  using justask::testing::messageOf;
  const std::string what = messageOf<justask::InvalidArgument>([&] { precomputeFeatures(other); });
  EXPECT_NE(what.find("the store " + out), std::string::npos) << what;
  EXPECT_NE(what.find("another model or other settings"), std::string::npos) << what;
  EXPECT_EQ(readFile(out), made);
  // replaceStale computes it again: the bytes of a fresh run with those settings.
  other.replaceStale = true;
  const PrecomputeResult again = precomputeFeatures(other);
  ASSERT_TRUE(again.complete);
  EXPECT_EQ(again.computed, again.viewpoints);
  PrecomputeOptions fresh = other;
  fresh.out = dir + "/fresh.tsv";
  ASSERT_TRUE(precomputeFeatures(fresh).complete);
  EXPECT_EQ(readFile(out), readFile(dir + "/fresh.tsv"));
  EXPECT_NE(readFile(out), made);
  EXPECT_TRUE(precomputeFeatures(other).alreadyDone);

  // A store without its fingerprint file (made elsewhere) is not taken as finished either.
  fs::remove(fingerprintPath(out));
  other.replaceStale = false;
  const std::string why = messageOf<justask::InvalidArgument>([&] { precomputeFeatures(other); });
  EXPECT_NE(why.find("has no " + fingerprintPath(out)), std::string::npos) << why;
  other.replaceStale = true;
  EXPECT_EQ(precomputeFeatures(other).computed, again.viewpoints);
  EXPECT_TRUE(fs::exists(fingerprintPath(out)));
}

TEST(FeaturesPrecompute, KilledCommandResumesToTheSameBytes) {
  JUSTASK_REQUIRE_PROGRAM();
  REQUIRE_FIXTURE();
  const std::string dir = justask::testing::freshDir("precompute_kill");
  const std::string base = quote(JUSTASK_BINARY) + " features --dataset " + quote(fixture().dataset) + " --model " +
                           quote(fixture().model) + " --scans " + fixture().scan +
                           " --width 192 --height 144 --no-progress --threads 1 --render-threads 1 --out ";
  ASSERT_EQ(std::system((base + quote(dir + "/full.tsv") + " > /dev/null").c_str()), 0);
  // Start, wait for a few records in the work log, kill -9.
  const std::string out = dir + "/killed.tsv";
  ASSERT_EQ(std::system((base + quote(out) + " > /dev/null 2>&1 & echo $! > " + quote(dir + "/pid")).c_str()), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const int pid = std::stoi(readFile(dir + "/pid"));
  const std::string log = workLogPath(out);
  bool sawRecords = false;  // polled for up to 60 s (a loaded machine starts slowly)
  for (int k = 0; k < 6000 && !sawRecords; ++k) {
    std::error_code ec;
    sawRecords = fs::exists(log, ec) && fs::file_size(log, ec) > 3000;
    if (!sawRecords) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(sawRecords) << "the work log never grew";
  EXPECT_FALSE(fs::exists(out)) << "the job finished before it was killed";
  const std::string again = base + quote(out) + " > " + quote(dir + "/again.txt");
  ASSERT_EQ(std::system(again.c_str()), 0) << readFile(dir + "/again.txt");
  EXPECT_NE(readFile(dir + "/again.txt").find("resumed from the work log"), std::string::npos);
  EXPECT_EQ(readFile(out), readFile(dir + "/full.tsv"));
}

TEST(FeaturesPrecompute, RefusesBadInputClearly) {
  JUSTASK_REQUIRE_PROGRAM();
  REQUIRE_FIXTURE();
  using justask::testing::messageOf;
  const std::string dir = justask::testing::freshDir("precompute_bad");
  PrecomputeOptions o = smallRun(dir + "/x.tsv");
  o.dataset = dir + "/no_such_dataset";
  EXPECT_NE(messageOf<justask::IoError>([&] { precomputeFeatures(o); }).find("dataset folder '" + o.dataset + "' not found"),
            std::string::npos);
  o = smallRun(dir + "/x.tsv");
  o.model = dir + "/missing.onnx";
  EXPECT_NE(messageOf<justask::IoError>([&] { precomputeFeatures(o); }).find("missing.onnx' not found"),
            std::string::npos);
  std::ofstream(dir + "/garbage.onnx") << "this is not an ONNX model";
  o.model = dir + "/garbage.onnx";
  EXPECT_NE(messageOf<justask::Error>([&] { precomputeFeatures(o); }).find("garbage.onnx"), std::string::npos);
  o = smallRun(dir + "/x.csv");
  EXPECT_NE(messageOf<justask::InvalidArgument>([&] { precomputeFeatures(o); }).find(".tsv, .h5 or .hdf5"),
            std::string::npos);
  o = smallRun(dir + "/x.tsv");
  o.scans = {"nosuchscan"};
  EXPECT_NE(messageOf<justask::IoError>([&] { precomputeFeatures(o); }).find("scan 'nosuchscan' not found"),
            std::string::npos);
  // A work log of other settings is not mixed in.
  o = smallRun(dir + "/y.tsv");
  o.stopAfter = 1;
  precomputeFeatures(o);
  o.stopAfter = 0;
  o.width = 80;
  EXPECT_NE(messageOf<justask::InvalidArgument>([&] { precomputeFeatures(o); }).find("remove it to start over"),
            std::string::npos);

  // The command line: one clear line, non-zero exit.
  const std::string cmd = quote(JUSTASK_BINARY) + " features --dataset " + quote(dir + "/nothing") + " --model " +
                          quote(fixture().model) + " --out " + quote(dir + "/z.tsv") + " > " + quote(dir + "/o.txt") +
                          " 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0);
  EXPECT_NE(readFile(dir + "/o.txt").find("not found"), std::string::npos) << readFile(dir + "/o.txt");
}

}  // namespace
