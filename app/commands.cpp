#include "commands.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "justask/bench/sim_bench.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/navgraph/graph_stats.h"
#include "justask/navgraph/sim_script.h"
#include "justask/tasks/baselines.h"
#include "justask/tasks/metrics.h"
#include "justask/tasks/tokenizer.h"

namespace justask::app {

using namespace justask::navgraph;
using namespace justask::tasks;

bool runsTorch(const std::string& name) {
  for (const char* n : {"agent", "bench", "cnn", "demo", "doctor", "experiment", "features", "serve", "speaker"}) {
    if (name == n) return true;
  }
  return false;
}

namespace {

std::shared_ptr<const NavGraphSet> loadGraphs(const std::string& dir) {
  return std::make_shared<const NavGraphSet>(NavGraphSet::load(dir));
}

void printSummary(std::ostream& out, const MetricSummary& m) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "episodes %zu\n"
                "  NE   %.3f m    SR   %.4f    OSR  %.4f    TL %.3f m    SPL %.4f\n"
                "  nDTW %.4f      SDTW %.4f    steps %.2f\n"
                "  questions/episode %.3f    move steps/episode %.3f    ask %% %.2f\n",
                m.episodes, m.navError, m.successRate, m.oracleSuccessRate, m.length, m.spl, m.ndtw,
                m.sdtw, m.steps, m.questions, m.moveSteps, 100.0 * m.askPercentage);
  out << buf;
}

}  // namespace

void addSimCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "Run scripted episodes through the simulator (JSON lines in and out)");
  auto graphs = std::make_shared<std::string>();
  auto script = std::make_shared<std::string>();
  auto camera = std::make_shared<CameraConfig>();
  cmd->add_option("--graphs", *graphs, "Connectivity folder (with scans.txt) or one connectivity file")->required();
  cmd->add_option("--script", *script, "JSON-lines script, '-' for stdin")->required();
  cmd->add_option("--width", camera->width, "Camera width, pixels")->capture_default_str();
  cmd->add_option("--height", camera->height, "Camera height, pixels")->capture_default_str();
  cmd->add_option("--vfov", camera->vfov, "Vertical field of view, radians")->capture_default_str();
  cmd->callback([=] {
    camera->validate();
    auto set = loadGraphs(*graphs);
    std::ios::sync_with_stdio(false);
    if (*script == "-") {
      runSimScript(set, std::cin, "<stdin>", std::cout, *camera);
    } else {
      std::ifstream in(*script);
      if (!in) throw IoError(*script + ": cannot open script");
      runSimScript(set, in, *script, std::cout, *camera);
    }
  });
}

void addEvalCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Score R2R trajectory files (NE, SR, OSR, TL, SPL, nDTW, SDTW, asking)");
  auto graphs = std::make_shared<std::string>();
  auto tasks = std::make_shared<std::string>();
  auto trajs = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  auto threshold = std::make_shared<double>(3.0);
  cmd->add_option("--graphs", *graphs, "Connectivity folder")->required();
  cmd->add_option("--tasks", *tasks, "R2R task file, e.g. R2R_val_seen.json")->required();
  cmd->add_option("--trajectories", *trajs, "Trajectory file to score")->required();
  cmd->add_option("--json", *json, "Write the summary and per-episode scores here");
  cmd->add_option("--threshold", *threshold, "Success radius, metres")->capture_default_str();
  cmd->callback([=] {
    auto set = loadGraphs(*graphs);
    const TaskSet ts = TaskSet::load(*tasks, set.get());
    Evaluator ev(*set, ts, *threshold);
    const auto scores = ev.scoreFile(*trajs);
    const auto summary = Evaluator::summarize(scores);
    printSummary(std::cout, summary);
    if (!json->empty()) writeFileAtomic(*json, scoresToJson(summary, scores));
  });
}

void addBaselineCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("baseline", "Run a baseline agent (shortest, random, stop) and write trajectories");
  auto agent = std::make_shared<std::string>();
  auto graphs = std::make_shared<std::string>();
  auto tasks = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto seed = std::make_shared<uint64_t>(1);
  auto batch = std::make_shared<int>(64);
  cmd->add_option("--agent", *agent, "shortest, random or stop")->required();
  cmd->add_option("--graphs", *graphs, "Connectivity folder")->required();
  cmd->add_option("--tasks", *tasks, "R2R task file")->required();
  cmd->add_option("--out", *out, "Trajectory file to write")->required();
  cmd->add_option("--seed", *seed, "Random seed (random agent)")->capture_default_str();
  cmd->add_option("--batch", *batch, "Episodes simulated together")->capture_default_str();
  cmd->callback([=] {
    const BaselineAgent a = parseBaselineAgent(*agent);
    if (*batch <= 0) throw InvalidArgument("--batch must be positive, got " + std::to_string(*batch));
    auto set = loadGraphs(*graphs);
    const TaskSet ts = TaskSet::load(*tasks, set.get());
    const auto trajectories = runBaseline(a, set, ts, *seed, *batch);
    writeTrajectories(*out, trajectories);
    std::cout << "wrote " << trajectories.size() << " trajectories to " << *out << "\n";
  });
}

void addVocabCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("vocab", "Build a vocabulary from R2R task files, or report a vocabulary's coverage");
  auto tasks = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto check = std::make_shared<std::string>();
  auto minCount = std::make_shared<int>(5);
  cmd->add_option("--tasks", *tasks, "R2R task file(s)")->required();
  cmd->add_option("--min-count", *minCount, "Keep words seen at least this often")->capture_default_str();
  cmd->add_option("--out", *out, "Write the vocabulary (train_vocab.txt format)");
  cmd->add_option("--coverage", *check, "Report the share of tokens this vocabulary file covers");
  cmd->callback([=] {
    std::vector<std::string> sentences;
    for (const auto& f : *tasks) {
      auto more = TaskSet::load(f).allInstructions();
      sentences.insert(sentences.end(), more.begin(), more.end());
    }
    if (!check->empty()) {
      const Vocab v = Vocab::load(*check);
      std::printf("%s covers %.2f%% of the tokens of %zu instructions\n", check->c_str(),
                  100.0 * vocabCoverage(v, sentences), sentences.size());
    }
    if (!out->empty()) {
      const Vocab v = buildVocab(sentences, *minCount);
      v.save(*out);
      std::printf("wrote %d words (plus <BOS>) to %s\n", v.size() - 1, out->c_str());
    }
    if (check->empty() && out->empty()) throw InvalidArgument("vocab: give --out and/or --coverage");
  });
}

void addNavgraphCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("navgraph", "Navigation graph tools");
  cmd->require_subcommand(1);
  auto* stats = cmd->add_subcommand("stats", "Counts, mean edge length, degrees and components of graphs");
  auto graphs = std::make_shared<std::string>();
  stats->add_option("--graphs", *graphs, "Connectivity folder or one connectivity file")->required();
  stats->callback([=] { std::cout << formatGraphStats(computeGraphStats(*loadGraphs(*graphs))); });
  addNavgraphBuildCommand(*cmd);
}

void addBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks; each prints a table and writes JSON with --json");
  bench->require_subcommand(1);
  auto* sim = bench->add_subcommand("sim", "Simulator steps/s, candidate queries/s, graph loading");
  auto opts = std::make_shared<bench::SimBenchOptions>();
  auto json = std::make_shared<std::string>();
  sim->add_option("--graphs", opts->graphs, "Connectivity folder (e.g. the 90 Matterport3D scans)")->required();
  sim->add_option("--seconds", opts->seconds, "Measuring time per figure")->capture_default_str();
  sim->add_option("--seed", opts->seed, "Seed")->capture_default_str();
  sim->add_option("--json", *json, "Write the figures as JSON");
  sim->callback([=] {
    if (!(opts->seconds > 0)) throw InvalidArgument("--seconds must be positive");
    const BenchReport r = bench::runSimBench(*opts);
    r.print(std::cout);
    if (!json->empty()) r.writeJson(*json);
  });
  addRenderBenchCommand(*bench);
  addFeatureBenchCommand(*bench);
  addRanksBenchCommand(*bench);
  addTrainBenchCommand(*bench);
  addServeBenchCommand(*bench);
}

}  // namespace justask::app
