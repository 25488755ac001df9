// End-to-end tests of the `justask` command line: the real binary is run on small fixture
// files, its exit code and output are checked.

#include <gtest/gtest.h>

#include "justask/core/blas_kernels.h"
#include "justask/core/file_util.h"
#include "justask/features/feature_store.h"
#include "justask/tasks/exploration.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct RunResult {
  int code = -1;    // exit status, -1 when killed by a signal
  std::string out;  // stdout
  std::string err;  // stderr
  std::string describe() const {
    return "exit " + std::to_string(code) + "\n--- stdout:\n" + out + "\n--- stderr:\n" + err;
  }
};

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

// The first line of `text` that starts with `prefix`, or empty.
std::string lineStartingWith(const std::string& text, const std::string& prefix) {
  for (const auto& l : lines(text)) {
    if (l.rfind(prefix, 0) == 0) return l;
  }
  return {};
}

// Viewpoints a (0,0), b (0,2), c (2,2), all at z 1.5; a-b and b-c unobstructed both ways.
std::string tinyConnectivity() {
  struct Vp {
    const char* id;
    double x, y;
    std::vector<bool> unobstructed;
  };
  const std::vector<Vp> vps = {{"a", 0, 0, {false, true, false}},
                               {"b", 0, 2, {true, false, true}},
                               {"c", 2, 2, {false, true, false}}};
  json arr = json::array();
  for (const auto& v : vps) {
    arr.push_back({{"image_id", v.id},
                   {"pose", {1, 0, 0, v.x, 0, 1, 0, v.y, 0, 0, 1, 1.5, 0, 0, 0, 1}},
                   {"included", true},
                   {"visible", v.unobstructed},
                   {"unobstructed", v.unobstructed},
                   {"height", 1.5}});
  }
  return arr.dump();
}

// One R2R task a -> b -> c with two instructions (two episodes).
std::string tinyTasks() {
  json tasks = json::array();
  tasks.push_back({{"distance", 4.0},
                   {"scan", "tiny"},
                   {"path_id", 7},
                   {"path", {"a", "b", "c"}},
                   {"heading", 0.0},
                   {"instructions", {"Walk forward, then turn right.", "Go to the far corner."}}});
  return tasks.dump(2);
}

const char* kGoodEpisode =
    R"({"mode":"discrete","scan":"tiny","viewpoint":"a","heading":0,"elevation":0,)"
    R"("actions":[{"index":1,"heading":0,"elevation":0}]})";

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("justask_cli_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    graphs_ = dir_ / "connectivity";
    writeText(graphs_ / "scans.txt", "tiny\n");
    writeText(graphs_ / "tiny_connectivity.json", tinyConnectivity());
    tasks_ = dir_ / "tasks" / "R2R_tiny.json";
    writeText(tasks_, tinyTasks());
  }
  void TearDown() override {
    if (!HasFailure()) {
      std::error_code ec;
      fs::remove_all(dir_, ec);
    }
  }

  // Runs `justask args...` with stdout and stderr captured to files.
  RunResult run(const std::vector<std::string>& args) {
    std::string cmd = shellQuote(JUSTASK_BINARY);
    for (const auto& a : args) cmd += " " + shellQuote(a);
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    cmd += " >" + shellQuote(out.string()) + " 2>" + shellQuote(err.string()) + " </dev/null";
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  std::string script(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    writeText(p, text);
    return p.string();
  }

  // Checks the one-line error report of a failed command; returns the line.
  static std::string expectOneErrorLine(const RunResult& r) {
    EXPECT_NE(r.code, 0) << r.describe();
    const auto errLines = lines(r.err);
    EXPECT_EQ(errLines.size(), 1u) << r.describe();
    if (errLines.empty()) return "";
    EXPECT_EQ(errLines[0].rfind("justask: error:", 0), 0u) << r.describe();
    return errLines[0];
  }

  fs::path dir_, graphs_, tasks_;
};

TEST_F(Cli, SimPrintsOneStatePerStep) {
  const std::string s = script("ok.jsonl", std::string(kGoodEpisode) + "\n");
  const RunResult r = run({"sim", "--graphs", graphs_.string(), "--script", s});
  ASSERT_EQ(r.code, 0) << r.describe();
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 2u) << r.describe();

  const json first = json::parse(out[0]);
  EXPECT_EQ(first.at("scan"), "tiny");
  EXPECT_EQ(first.at("viewpoint"), "a");
  EXPECT_EQ(first.at("viewIndex"), 12);
  EXPECT_EQ(first.at("step"), 0);
  EXPECT_NEAR(first.at("heading").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(first.at("elevation").get<double>(), 0.0, 1e-9);
  const json& nav = first.at("navigable");
  ASSERT_EQ(nav.size(), 2u) << out[0];  // c is not unobstructed from a
  EXPECT_EQ(nav[0].at("id"), "a");
  EXPECT_NEAR(nav[0].at("rel_distance").get<double>(), 0.0, 1e-9);
  EXPECT_EQ(nav[1].at("id"), "b");
  EXPECT_NEAR(nav[1].at("rel_heading").get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(nav[1].at("rel_elevation").get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(nav[1].at("rel_distance").get<double>(), 2.0, 1e-6);

  const json second = json::parse(out[1]);
  EXPECT_EQ(second.at("viewpoint"), "b");
  EXPECT_EQ(second.at("step"), 1);
  // From b, facing +y, both a (behind) and c (right, 90 degrees) are outside an 80-degree
  // horizontal field of view: only b itself is navigable.
  ASSERT_GE(second.at("navigable").size(), 1u);
  EXPECT_EQ(second["navigable"][0].at("id"), "b");
  EXPECT_EQ(r.err, "");
}

TEST_F(Cli, SimReadsScriptFromStdin) {
  const std::string s = script("ok.jsonl", std::string(kGoodEpisode) + "\n\n" + kGoodEpisode + "\n");
  std::string cmd = shellQuote(JUSTASK_BINARY) + " sim --graphs " + shellQuote(graphs_.string()) +
                    " --script - <" + shellQuote(s) + " >" + shellQuote((dir_ / "o.txt").string()) +
                    " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  const std::string out = slurp(dir_ / "o.txt");
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_EQ(lines(out).size(), 4u) << out;  // blank lines are skipped
}

TEST_F(Cli, SimMalformedLineNamesFileAndLine) {
  const std::string s = script("bad.jsonl", std::string(kGoodEpisode) + "\n{\"scan\": \"tiny\", oops\n");
  const RunResult r = run({"sim", "--graphs", graphs_.string(), "--script", s});
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find(s), std::string::npos) << line;
  EXPECT_NE(line.find("line 2"), std::string::npos) << line;
  // The states of line 1 stay printed.
  EXPECT_EQ(lines(r.out).size(), 2u) << r.describe();
}

TEST_F(Cli, SimUnknownViewpointIsNamed) {
  const std::string s = script(
      "unknown.jsonl",
      R"({"mode":"discrete","scan":"tiny","viewpoint":"nowhere_42","heading":0,"elevation":0})"
      "\n");
  const RunResult r = run({"sim", "--graphs", graphs_.string(), "--script", s});
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find("nowhere_42"), std::string::npos) << line;
  EXPECT_NE(line.find("line 1"), std::string::npos) << line;
}

TEST_F(Cli, SimUnknownScanIsNamed) {
  const std::string s = script(
      "unknown_scan.jsonl",
      R"({"mode":"discrete","scan":"atlantis","viewpoint":"a","heading":0,"elevation":0})"
      "\n");
  const RunResult r = run({"sim", "--graphs", graphs_.string(), "--script", s});
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find("atlantis"), std::string::npos) << line;
}

TEST_F(Cli, SimBadActionIndexIsOutOfRange) {
  const std::string s = script(
      "bad_action.jsonl",
      R"({"mode":"discrete","scan":"tiny","viewpoint":"a","heading":0,"elevation":0,)"
      R"("actions":[{"index":5,"heading":0,"elevation":0}]})"
      "\n");
  const RunResult r = run({"sim", "--graphs", graphs_.string(), "--script", s});
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find("out of range"), std::string::npos) << line;
  EXPECT_NE(line.find("line 1"), std::string::npos) << line;
  // 2^32 does not wrap to index 0 (which would be a valid "stay").
  const std::string wrap = script(
      "wrap_action.jsonl",
      R"({"mode":"discrete","scan":"tiny","viewpoint":"a","heading":0,"elevation":0,)"
      R"("actions":[{"index":4294967296,"heading":0,"elevation":0}]})"
      "\n");
  const std::string wline = expectOneErrorLine(run({"sim", "--graphs", graphs_.string(), "--script", wrap}));
  EXPECT_NE(wline.find("line 1, action 0: key 'index': expected an integer, got 4294967296"), std::string::npos) << wline;
}

TEST_F(Cli, SimMissingScriptFileIsNamed) {
  const std::string missing = (dir_ / "no_such_script.jsonl").string();
  const RunResult r = run({"sim", "--graphs", graphs_.string(), "--script", missing});
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find(missing), std::string::npos) << line;
}

TEST_F(Cli, ShortestBaselineScoresSuccessRateOne) {
  const std::string traj = (dir_ / "out" / "shortest.json").string();
  const RunResult b = run({"baseline", "--agent", "shortest", "--graphs", graphs_.string(), "--tasks",
                           tasks_.string(), "--out", traj});
  ASSERT_EQ(b.code, 0) << b.describe();
  EXPECT_NE(b.out.find("wrote 2 trajectories"), std::string::npos) << b.describe();
  ASSERT_TRUE(fs::is_regular_file(traj));

  const std::string results = (dir_ / "out" / "results.json").string();
  const RunResult e = run({"eval", "--graphs", graphs_.string(), "--tasks", tasks_.string(),
                           "--trajectories", traj, "--json", results});
  ASSERT_EQ(e.code, 0) << e.describe();
  EXPECT_NE(e.out.find("episodes 2"), std::string::npos) << e.describe();
  const json j = json::parse(slurp(results));
  const json& summary = j.at("summary");
  EXPECT_DOUBLE_EQ(summary.at("success_rate").get<double>(), 1.0) << summary.dump();
  EXPECT_EQ(summary.at("episodes"), 2);
  ASSERT_TRUE(j.at("episodes").is_array());
  EXPECT_EQ(j["episodes"].size(), 2u);
}

TEST_F(Cli, StopBaselineFailsTheFourMetreTask) {
  const std::string traj = (dir_ / "stop.json").string();
  const RunResult b = run({"baseline", "--agent", "stop", "--graphs", graphs_.string(), "--tasks",
                           tasks_.string(), "--out", traj});
  ASSERT_EQ(b.code, 0) << b.describe();
  const std::string results = (dir_ / "stop_results.json").string();
  const RunResult e = run({"eval", "--graphs", graphs_.string(), "--tasks", tasks_.string(),
                           "--trajectories", traj, "--json", results});
  ASSERT_EQ(e.code, 0) << e.describe();
  const json j = json::parse(slurp(results));
  EXPECT_DOUBLE_EQ(j.at("summary").at("success_rate").get<double>(), 0.0);
}

TEST_F(Cli, UnknownBaselineAgentListsTheNames) {
  const RunResult r = run({"baseline", "--agent", "nosuch", "--graphs", graphs_.string(), "--tasks",
                           tasks_.string(), "--out", (dir_ / "t.json").string()});
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find("nosuch"), std::string::npos) << line;
  EXPECT_NE(line.find("shortest, random or stop"), std::string::npos) << line;
  EXPECT_FALSE(fs::exists(dir_ / "t.json"));
}

TEST_F(Cli, EvalMissingConnectivityFolderIsNamed) {
  const std::string missing = (dir_ / "no_such_connectivity").string();
  const std::string traj = script("traj.json", "[]");
  const RunResult r = run({"eval", "--graphs", missing, "--tasks", tasks_.string(), "--trajectories",
                           traj});
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find(missing), std::string::npos) << line;
}

TEST_F(Cli, BenchSimPrintsTableAndWritesJson) {
  const std::string out = (dir_ / "bench" / "sim.json").string();
  const RunResult r = run({"bench", "sim", "--graphs", graphs_.string(), "--seconds", "0.05", "--json", out});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_NE(r.out.find("steps/s batch 1"), std::string::npos) << r.describe();
  EXPECT_NE(r.out.find("steps/s batch 64"), std::string::npos) << r.describe();
  const json j = json::parse(slurp(out));
  EXPECT_EQ(j.at("bench"), "sim");
  ASSERT_TRUE(j.at("figures").is_array());
  ASSERT_FALSE(j["figures"].empty());
  bool found = false;
  for (const auto& f : j["figures"]) {
    EXPECT_TRUE(f.at("value").is_number()) << f.dump();
    if (f.at("name") == "steps/s batch 1") {
      found = true;
      EXPECT_GT(f["value"].get<double>(), 0.0) << f.dump();
    }
  }
  EXPECT_TRUE(found) << j.dump(2);
}

// `bench train` on the fixture's tasks (one tiny run per input; EnvDrop sizes): every figure,
// and the settings say the threads wait passively (re-executed with OMP_WAIT_POLICY=PASSIVE,
// which its child processes inherit).
TEST_F(Cli, BenchTrainMeasuresEveryInput) {
  const std::string vocab = (dir_ / "vocab.txt").string();
  RunResult r = run({"vocab", "--tasks", tasks_.string(), "--min-count", "1", "--out", vocab});
  ASSERT_EQ(r.code, 0) << r.describe();
  const std::string out = (dir_ / "bench" / "train.json").string();
  {
    const justask::testing::EnvGuard wait("OMP_WAIT_POLICY");
    unsetenv("OMP_WAIT_POLICY");
    r = run({"bench", "train", "--graphs", graphs_.string(), "--vocab", vocab, "--tasks", tasks_.string(), "--batch",
             "2", "--warmup", "0", "--iterations", "1", "--json", out});
  }
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_NE(r.out.find("threads: 1 (torch and OpenBLAS; OMP_WAIT_POLICY PASSIVE)"), std::string::npos) << r.describe();
  const json j = json::parse(slurp(out));
  std::set<std::string> names;
  for (const auto& f : j.at("figures")) {
    names.insert(f.at("name").get<std::string>());
    EXPECT_GT(f.at("value").get<double>(), 0.0) << f.dump();
  }
  EXPECT_TRUE(names.count("2048-d two threads / one")) << j.dump(2);
  for (const std::string input : {"2048-d", "512-d", "blind"}) {
    for (const std::string figure : {" s/iteration", " iterations/s", " peak memory", " peak anonymous memory"}) {
      EXPECT_TRUE(names.count(input + figure)) << input + figure << "\n" << j.dump(2);
    }
  }
}

// `bench features` with a small "full-size" store: the conversion and open figures, the float32
// store mapped (every viewpoint), the float16 one read.
TEST_F(Cli, BenchFeaturesMeasuresTheStoreFigures) {
  const std::string out = (dir_ / "bench" / "features.json").string();
  const RunResult r = run({"bench", "features", "--no-resnet", "--seconds", "0.05", "--viewpoints", "1",
                           "--store-viewpoints", "30", "--store-dim", "16", "--threads", "1", "--json", out});
  ASSERT_EQ(r.code, 0) << r.describe();
  const json j = json::parse(slurp(out));
  std::map<std::string, json> figures;
  for (const auto& f : j.at("figures")) figures[f.at("name").get<std::string>()] = f;
  for (const std::string name : {"legacy TSV -> float32 HDF5", "plain read of the TSV", "plain write of the store's bytes",
                                 "conversion / (plain read + plain write)",
                                 "full-size store open, float32 HDF5 (mapped)", "full-size store open, float16 HDF5 (read)",
                                 "full-size store first pass, float32 HDF5 (mapped)"}) {
    ASSERT_TRUE(figures.count(name)) << name << "\n" << j.dump(2);
    EXPECT_GT(figures[name].at("value").get<double>(), 0.0) << name;
  }
  EXPECT_NE(figures["full-size store open, float32 HDF5 (mapped)"]["note"].get<std::string>().find("30 viewpoints, 30 mapped"),
            std::string::npos);
  EXPECT_NE(figures["full-size store open, float16 HDF5 (read)"]["note"].get<std::string>().find("30 viewpoints, 0 mapped"),
            std::string::npos);
  EXPECT_TRUE(figures.count("end-to-end render + default CNN 224x224")) << j.dump(2);
}

TEST_F(Cli, BenchSimRejectsNonPositiveSeconds) {
  const RunResult r = run({"bench", "sim", "--graphs", graphs_.string(), "--seconds", "0"});
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find("--seconds"), std::string::npos) << line;
}

TEST_F(Cli, DemoRunsAndShortestSucceeds) {
  const std::string out = (dir_ / "demo").string();
  const RunResult r = run({"demo", "--out", out, "--houses", "3", "--paths", "6"});
  ASSERT_EQ(r.code, 0) << r.describe();
  bool found = false;
  for (const auto& l : lines(r.out)) {
    std::istringstream in(l);
    std::string agent, ne, sr;
    in >> agent >> ne >> sr;
    if (agent != "shortest") continue;
    found = true;
    EXPECT_EQ(sr, "1.000") << l;
  }
  EXPECT_TRUE(found) << r.describe();
  EXPECT_TRUE(fs::is_regular_file(fs::path(out) / "results" / "shortest.json"));
  EXPECT_TRUE(fs::is_regular_file(fs::path(out) / "dataset" / "connectivity" / "scans.txt"));
  EXPECT_TRUE(fs::is_regular_file(fs::path(out) / "dataset" / "tasks" / "R2R_val_unseen.json"));
  // The interaction log: every question has its snapshot, and the log feeds `tasks augment`
  // and `tasks split` works on the unseen tasks (human-guided exploration's data).
  const fs::path log = fs::path(out) / "snapshots" / "interactions.jsonl";
  const auto records = justask::tasks::readInteractionLog(log.string());
  ASSERT_FALSE(records.empty());
  size_t questions = 0;
  for (const auto& rec : records) {
    for (const auto& q : rec.questions) {
      ++questions;
      EXPECT_TRUE(fs::is_regular_file(log.parent_path() / q.snapshot)) << q.snapshot;
      EXPECT_GE(q.answerLabel, 0);
    }
  }
  EXPECT_GT(questions, 0u);
  const std::string aug = (dir_ / "aug.json").string();
  RunResult a = run({"tasks", "augment", "--log", log.string(), "--graphs", out + "/dataset/connectivity", "--out", aug});
  ASSERT_EQ(a.code, 0) << a.describe();
  EXPECT_FALSE(justask::tasks::TaskSet::load(aug).tasks().empty());
  a = run({"tasks", "split", "--tasks", out + "/dataset/tasks/R2R_val_unseen.json", "--out-a", (dir_ / "ta.json").string(),
           "--out-b", (dir_ / "tb.json").string()});
  ASSERT_EQ(a.code, 0) << a.describe();
  EXPECT_NE(a.out.find("disjoint split"), std::string::npos) << a.describe();
  a = run({"tasks", "augment", "--log", log.string(), "--size", "100000", "--out", aug});
  EXPECT_NE(a.code, 0);
  EXPECT_NE(a.err.find("--size"), std::string::npos) << a.describe();

  // Pre-exploration paths in T_b's houses, never a T_a or T_b path.
  const std::string conn = out + "/dataset/connectivity", pre = (dir_ / "pre.json").string();
  a = run({"tasks", "sample", "--graphs", conn, "--scans-from", (dir_ / "tb.json").string(), "--exclude",
           (dir_ / "ta.json").string(), (dir_ / "tb.json").string(), "--count", "10", "--out", pre});
  ASSERT_EQ(a.code, 0) << a.describe();
  const auto unseen = justask::tasks::TaskSet::load(out + "/dataset/tasks/R2R_val_unseen.json");
  const auto sampled = justask::tasks::TaskSet::load(pre);
  ASSERT_EQ(sampled.tasks().size(), 10u);
  for (const auto& p : sampled.tasks()) {
    for (const auto& t : unseen.tasks()) {
      EXPECT_FALSE(p.scan == t.scan && p.path.front() == t.path.front() && p.path.back() == t.path.back()) << p.pathId;
    }
  }
  // Holding out houses: tasks filter splits by scan; a scan with no task is refused.
  const std::string scan = unseen.tasks().front().scan;
  a = run({"tasks", "filter", "--tasks", out + "/dataset/tasks/R2R_val_unseen.json", "--scans", scan, "--out",
           (dir_ / "in.json").string(), "--rest", (dir_ / "rest.json").string()});
  ASSERT_EQ(a.code, 0) << a.describe();
  const auto in = justask::tasks::TaskSet::load((dir_ / "in.json").string());
  const auto rest = justask::tasks::TaskSet::load((dir_ / "rest.json").string());
  EXPECT_EQ(in.episodes().size() + rest.episodes().size(), unseen.episodes().size());
  for (const auto& t : in.tasks()) EXPECT_EQ(t.scan, scan);
  for (const auto& t : rest.tasks()) EXPECT_NE(t.scan, scan);
  a = run({"tasks", "filter", "--tasks", pre, "--scans", "no_such_scan", "--out", (dir_ / "in.json").string()});
  EXPECT_NE(a.code, 0);
  EXPECT_NE(a.err.find("no_such_scan"), std::string::npos) << a.describe();

  // The whole comparison through the CLI, on the demo's unseen features with the shipped
  // agents and a speaker of two iterations.
  const std::string feats = out + "/features/default_cnn_unseen.h5";
  const std::string vocab = std::string(JUSTASK_SOURCE_DIR) + "/assets/agents/procedural_vocab.txt";
  const std::string agents = std::string(JUSTASK_SOURCE_DIR) + "/assets/agents/";
  a = run({"speaker", "train", "--graphs", conn, "--vocab", vocab, "--features", feats, "--train",
           (dir_ / "ta.json").string(), "--out", (dir_ / "speaker").string(), "--iterations", "2", "--hidden", "32",
           "--word-embedding", "16", "--quiet"});
  ASSERT_EQ(a.code, 0) << a.describe();
  const std::string results = (dir_ / "exploration.json").string();
  a = run({"experiment", "exploration", "--graphs", conn, "--vocab", vocab, "--features", feats, "--tasks",
           out + "/dataset/tasks/R2R_val_unseen.json", "--base", agents + "procedural_base.pt", "--asa",
           agents + "procedural_asa.pt", "--speaker", (dir_ / "speaker" / "best.pt").string(), "--runs",
           (dir_ / "exploration").string(), "--sizes", "2,100000", "--iterations", "1", "--threads", "1", "--quiet",
           "--out", results});
  ASSERT_EQ(a.code, 0) << a.describe();
  const auto j = nlohmann::json::parse(justask::readFile(results));
  ASSERT_EQ(j["rows"].size(), 5u);  // base, then hge and pre at 2 and at all usable episodes
  EXPECT_EQ(j["rows"][1]["method"], "hge");
  EXPECT_EQ(j["rows"][2]["method"], "pre");
  EXPECT_EQ(j["rows"][4]["size"], j["hge_available"]);
  EXPECT_EQ(j["clamped_sizes"], nlohmann::json::array({100000}));
  const std::string command = j["command"].get<std::string>();
  EXPECT_NE(command.find("experiment exploration"), std::string::npos) << command;
  EXPECT_NE(command.find(" --quiet"), std::string::npos) << command;  // a flag, without a value
  EXPECT_EQ(command.find("--quiet true"), std::string::npos) << command;
  a = run({"experiment", "exploration", "--graphs", conn, "--vocab", vocab, "--features", feats, "--tasks",
           out + "/dataset/tasks/R2R_val_unseen.json", "--base", agents + "procedural_base.pt", "--asa",
           agents + "procedural_asa.pt", "--runs", (dir_ / "exploration").string(), "--out", results});
  EXPECT_NE(a.code, 0);
  EXPECT_NE(a.err.find("--speaker"), std::string::npos) << a.describe();
}

TEST_F(Cli, FeaturesConvertRoundTrip) {
  // Two viewpoints, D = 2, written through the library, then TSV -> HDF5 (float32) -> TSV.
  justask::features::FeatureStore store;
  for (int k = 0; k < 2; ++k) {
    justask::features::ViewpointFeatures f;
    f.scan = "tiny";
    f.viewpoint = k ? "b" : "a";
    for (int i = 0; i < 72; ++i) f.data.push_back(0.25f * float(i) - float(k));
    store.put(f);
  }
  const std::string tsv = (dir_ / "f.tsv").string(), h5 = (dir_ / "f.h5").string(), back = (dir_ / "g.tsv").string();
  justask::features::saveFeatureStore(store, tsv, justask::features::Precision::Float32);
  RunResult r = run({"features", "convert", "--in", tsv, "--out", h5});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_NE(r.out.find("converted 2 viewpoints x 36 x 2"), std::string::npos) << r.describe();
  r = run({"features", "convert", "--in", h5, "--out", back});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_EQ(justask::readFile(back), justask::readFile(tsv));
  r = run({"features", "convert", "--in", (dir_ / "none.tsv").string(), "--out", back});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("none.tsv"), std::string::npos) << r.describe();
}

// OPENBLAS_CORETYPE=Haswell (this machine's environment sets it) on a CPU with AVX-512:
// justask re-executes itself with the SkylakeX kernels; JUSTASK_BLAS=keep keeps Haswell.
TEST_F(Cli, DoctorRunsAvx512BlasKernelsWhereTheCpuHasThem) {
  auto blasLine = [](const RunResult& r) { return lineStartingWith(r.out, "BLAS kernels:"); };
  RunResult chosen, kept;
  {
    const justask::testing::EnvGuard core("OPENBLAS_CORETYPE"), mode("JUSTASK_BLAS");
    setenv("OPENBLAS_CORETYPE", "Haswell", 1);
    unsetenv("JUSTASK_BLAS");
    chosen = run({"doctor"});
    setenv("JUSTASK_BLAS", "keep", 1);
    kept = run({"doctor"});
  }
  ASSERT_EQ(chosen.code, 0) << chosen.describe();
  ASSERT_EQ(kept.code, 0) << kept.describe();
  EXPECT_EQ(blasLine(kept), "BLAS kernels: OpenBLAS Haswell (OPENBLAS_CORETYPE=Haswell)") << kept.describe();
  const bool avx512 = justask::cpuHasAvx512();
  EXPECT_EQ(blasLine(chosen), avx512 ? "BLAS kernels: OpenBLAS SkylakeX (OPENBLAS_CORETYPE=SkylakeX)"
                                     : "BLAS kernels: OpenBLAS Haswell (OPENBLAS_CORETYPE=Haswell)")
      << chosen.describe();
}

// Commands that run torch re-execute with OMP_WAIT_POLICY=PASSIVE where it is unset (torch's
// idle threads would otherwise spin and take the cores from OpenBLAS's); a value set is kept.
TEST_F(Cli, TorchCommandsLetIdleThreadsWaitPassively) {
  auto waitLine = [](const RunResult& r) { return lineStartingWith(r.out, "torch threads wait:"); };
  RunResult unset, active;
  {
    const justask::testing::EnvGuard wait("OMP_WAIT_POLICY");
    unsetenv("OMP_WAIT_POLICY");
    unset = run({"doctor"});
    setenv("OMP_WAIT_POLICY", "ACTIVE", 1);
    active = run({"doctor"});
  }
  ASSERT_EQ(unset.code, 0) << unset.describe();
  EXPECT_EQ(waitLine(unset), "torch threads wait: OMP_WAIT_POLICY=PASSIVE") << unset.describe();
  EXPECT_EQ(waitLine(active), "torch threads wait: OMP_WAIT_POLICY=ACTIVE") << active.describe();
}

TEST_F(Cli, BadJustaskBlasValueIsNamed) {
  RunResult r;
  {
    const justask::testing::EnvGuard mode("JUSTASK_BLAS");
    setenv("JUSTASK_BLAS", "kep", 1);
    r = run({"doctor"});
  }
  const std::string line = expectOneErrorLine(r);
  EXPECT_NE(line.find("JUSTASK_BLAS"), std::string::npos) << line;
  EXPECT_NE(line.find("'kep'"), std::string::npos) << line;
}

TEST_F(Cli, NoSubcommandFails) {
  const RunResult r = run({});
  EXPECT_NE(r.code, 0) << r.describe();
}

TEST_F(Cli, ExitStatusSaysBadUsageFromBadInput) {
  // 2: bad usage (unknown flag, missing required flag); 1: bad input; 0: --help.
  EXPECT_EQ(run({"sim", "--graphs", graphs_.string(), "--no-such-flag"}).code, 2);
  EXPECT_EQ(run({"sim"}).code, 2);
  EXPECT_EQ(run({"frobnicate"}).code, 2);
  EXPECT_EQ(run({"sim", "--help"}).code, 0);
  const RunResult bad = run({"sim", "--graphs", (dir_ / "missing").string(), "--script", (dir_ / "s.jsonl").string()});
  EXPECT_EQ(bad.code, 1) << bad.describe();
}

TEST_F(Cli, AgentTrainEvalExperimentAndReport) {
  const std::string vocab = (dir_ / "vocab.txt").string();
  RunResult r = run({"vocab", "--tasks", tasks_.string(), "--min-count", "1", "--out", vocab});
  ASSERT_EQ(r.code, 0) << r.describe();
  const std::string runDir = (dir_ / "run").string();
  r = run({"agent", "train", "--graphs", graphs_.string(), "--vocab", vocab, "--train", tasks_.string(), "--val",
           tasks_.string(), "--out", runDir, "--iterations", "6", "--batch", "4", "--hidden", "16", "--eval-every", "3",
           "--threads", "1", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_TRUE(fs::exists(runDir + "/best.pt"));
  EXPECT_EQ(lines(slurp(runDir + "/log.jsonl")).size(), 6u);
  // MC asking at every step with the oracle follows the shortest path; `eval` re-scores the file.
  const std::string traj = (dir_ / "mc.json").string(), scores = (dir_ / "mc_scores.json").string();
  r = run({"agent", "eval", "--graphs", graphs_.string(), "--vocab", vocab, "--agent", runDir + "/best.pt", "--tasks",
           tasks_.string(), "--policy", "mc", "--epsilon", "1.01", "--out", traj, "--json", scores});
  ASSERT_EQ(r.code, 0) << r.describe();
  const json s = json::parse(slurp(scores));
  EXPECT_DOUBLE_EQ(s["summary"]["success_rate"].get<double>(), 1.0) << s.dump();
  EXPECT_GT(s["summary"]["questions"].get<double>(), 0.0);
  r = run({"eval", "--graphs", graphs_.string(), "--tasks", tasks_.string(), "--trajectories", traj});
  ASSERT_EQ(r.code, 0) << r.describe();
  // The experiments write results JSON; the report renders them.
  const std::string results = (dir_ / "results").string();
  r = run({"experiment", "mc", "--graphs", graphs_.string(), "--vocab", vocab, "--agent", runDir + "/best.pt",
           "--tasks", tasks_.string(), "--epsilons", "0.2,0.6", "--out", results + "/mc.json"});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_EQ(json::parse(slurp(results + "/mc.json"))["rows"].size(), 3u);
  // Answer noise: an ASA from the base runs at every C; `--train-noises 0.4` trains one under
  // C = 0.4 from the base, which runs at 0.4 only.
  const std::string asaDir = (dir_ / "asa").string();
  r = run({"agent", "train", "--graphs", graphs_.string(), "--vocab", vocab, "--train", tasks_.string(), "--out", asaDir,
           "--policy", "asa", "--init", runDir + "/best.pt", "--iterations", "2", "--batch", "4", "--hidden", "16",
           "--threads", "1", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.describe();
  const std::vector<std::string> noise = {"experiment", "noise", "--graphs", graphs_.string(), "--vocab", vocab, "--tasks",
                                          tasks_.string(), "--base", runDir + "/best.pt", "--asa", asaDir + "/last.pt",
                                          "--noises", "0,0.4"};
  auto with = [&](std::vector<std::string> a, const std::vector<std::string>& more) {
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  r = run(with(noise, {"--train-noises", "0.4", "--train-tasks", tasks_.string(), "--runs", (dir_ / "runs").string(),
                       "--iterations", "2", "--out", results + "/noise.json"}));
  ASSERT_EQ(r.code, 0) << r.describe();
  const json rows = json::parse(slurp(results + "/noise.json"))["rows"];
  ASSERT_EQ(rows.size(), 5u) << rows.dump();
  EXPECT_EQ(rows[4]["trained_noise"].get<double>(), 0.4);
  EXPECT_TRUE(rows[4]["under_noise"].get<bool>());
  EXPECT_TRUE(fs::exists(dir_ / "runs/asa_noise_0.40/last.pt"));
  EXPECT_NE(expectOneErrorLine(run(with(noise, {"--asa-under-noise", asaDir + "/last.pt", "--out", results + "/x.json"})))
                .find(asaDir + "/last.pt: trained with exact answers"),
            std::string::npos);
  EXPECT_NE(expectOneErrorLine(run(with(noise, {"--train-noises", "0.4,1.5", "--train-tasks", tasks_.string(), "--runs",
                                                (dir_ / "runs2").string(), "--out", results + "/x.json"})))
                .find("--train-noises: 1.5"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "runs2"));  // checked before anything is trained
  EXPECT_NE(expectOneErrorLine(run(with(noise, {"--train-noises", "0.4", "--out", results + "/x.json"})))
                .find("--train-noises needs --train-tasks and --runs"),
            std::string::npos);
  r = run({"report", results, "-o", (dir_ / "report.html").string()});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_NE(slurp(dir_ / "report.html").find("<svg"), std::string::npos);
  // Bad input: a base agent asked to run as ASA; a file that is not an agent.
  r = run({"agent", "eval", "--graphs", graphs_.string(), "--vocab", vocab, "--agent", runDir + "/best.pt", "--tasks",
           tasks_.string(), "--policy", "asa"});
  EXPECT_NE(expectOneErrorLine(r).find("trained as ASA"), std::string::npos);
  r = run({"agent", "eval", "--graphs", graphs_.string(), "--vocab", vocab, "--agent", vocab, "--tasks", tasks_.string()});
  EXPECT_NE(expectOneErrorLine(r).find(vocab), std::string::npos);
  r = run({"agent", "train", "--graphs", graphs_.string(), "--vocab", vocab, "--train", tasks_.string(), "--out",
           (dir_ / "run2").string(), "--resume"});
  EXPECT_NE(expectOneErrorLine(r).find("checkpoint"), std::string::npos);
}

TEST_F(Cli, AgentEndToEndOptionErrorsAreNamed) {
  const std::string vocab = (dir_ / "vocab.txt").string();
  ASSERT_EQ(run({"vocab", "--tasks", tasks_.string(), "--min-count", "1", "--out", vocab}).code, 0);
  const std::vector<std::string> base = {"agent", "train", "--graphs", graphs_.string(), "--vocab", vocab,
                                         "--train", tasks_.string(), "--out", (dir_ / "run").string()};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return expectOneErrorLine(run(a));
  };
  const std::string missing = (dir_ / "no_dataset").string();
  std::string line = with({"--pixels", missing});
  EXPECT_NE(line.find(missing), std::string::npos) << line;
  line = with({"--pixels", missing, "--features", "f.h5"});
  EXPECT_NE(line.find("--pixels and --features"), std::string::npos) << line;
  line = with({"--cnn", "m.onnx"});
  EXPECT_NE(line.find("--cnn m.onnx needs --pixels"), std::string::npos) << line;
  line = with({"--fine-tune-cnn"});
  EXPECT_NE(line.find("fine_tune_cnn"), std::string::npos) << line;
  // A value given is checked even where it equals an old "unset" marker (-1 trained forever).
  line = with({"--iterations", "-1"});
  EXPECT_NE(line.find("'iterations': expected an integer >= 0, got -1"), std::string::npos) << line;
  line = with({"--batch", "100000000"});
  EXPECT_NE(line.find("'batch_size': expected an integer in [1, 4096]"), std::string::npos) << line;
}

}  // namespace
