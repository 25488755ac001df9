// `justask demo`: the main job on the embedded default. Until the procedural houses land it
// makes small synthetic graphs, writes them in the Matterport layout, samples R2R-style tasks,
// runs the baseline agents through the simulator and scores them.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "justask/core/file_util.h"
#include "justask/navgraph/baselines.h"
#include "justask/navgraph/metrics.h"
#include "justask/navgraph/sim_script.h"
#include "justask/navgraph/synthetic.h"

namespace justask::app {

using namespace justask::navgraph;

namespace {

void runDemo(const std::string& out, uint64_t seed) {
  const std::string conn = joinPath(out, "connectivity");
  const std::string tasksFile = joinPath(out, "tasks/R2R_demo.json");
  std::cout << "== 1. synthetic scans -> " << conn << "\n";
  std::string scanList;
  TaskSet tasks;
  const int kScans = 3, kTasksPerScan = 20;
  for (int s = 0; s < kScans; ++s) {
    const std::string scan = "demo" + std::to_string(s);
    auto g = makeSyntheticGraph(scan, seed * 1000 + uint64_t(s), 3 + s, 2);
    writeFileAtomic(joinPath(conn, scan + "_connectivity.json"), g->toJson());
    scanList += scan + "\n";
    sampleSyntheticTasks(*g, kTasksPerScan, seed * 77 + uint64_t(s), tasks, 1000 * (s + 1));
  }
  writeFileAtomic(joinPath(conn, "scans.txt"), scanList);
  tasks.save(tasksFile);

  // From here on everything reads the files back, as a user's run would.
  auto graphs = std::make_shared<const NavGraphSet>(NavGraphSet::load(conn));
  const TaskSet loaded = TaskSet::load(tasksFile, graphs.get());
  int vps = 0;
  size_t edges = 0;
  for (int s = 0; s < graphs->size(); ++s) {
    vps += graphs->at(s).numIncluded();
    edges += graphs->at(s).edges().size();
  }
  std::cout << "   " << graphs->size() << " scans, " << vps << " included viewpoints, " << edges
            << " edges; " << loaded.episodes().size() << " episodes in " << tasksFile << "\n";

  std::cout << "== 2. simulator: one scripted episode (justask sim)\n";
  const auto& first = loaded.tasks().front();
  std::ostringstream script;
  script << "{\"mode\":\"discrete\",\"scan\":\"" << first.scan << "\",\"viewpoint\":\"" << first.path[0]
         << "\",\"heading\":" << first.heading
         << ",\"elevation\":0,\"actions\":[{\"index\":0,\"heading\":1,\"elevation\":0},{\"index\":1,"
            "\"heading\":0,\"elevation\":0}]}\n";
  std::istringstream in(script.str());
  std::ostringstream states;
  runSimScript(graphs, in, "<demo script>", states, CameraConfig{});
  std::cout << states.str();

  std::cout << "== 3. baseline agents, scored (justask baseline / justask eval)\n";
  std::printf("   %-9s %7s %7s %7s %7s %7s %7s %7s\n", "agent", "NE", "SR", "OSR", "TL", "SPL", "nDTW", "steps");
  Evaluator ev(*graphs, loaded);
  for (const char* name : {"shortest", "random", "stop"}) {
    const auto trajs = runBaseline(parseBaselineAgent(name), graphs, loaded, seed);
    const std::string file = joinPath(out, std::string("trajectories/") + name + ".json");
    writeTrajectories(file, trajs);
    const auto scores = ev.scoreAll(readTrajectories(file));
    const auto m = Evaluator::summarize(scores);
    writeFileAtomic(joinPath(out, std::string("results/") + name + ".json"), scoresToJson(m, scores));
    std::printf("   %-9s %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.2f\n", name, m.navError, m.successRate,
                m.oracleSuccessRate, m.length, m.spl, m.ndtw, m.steps);
  }
  std::cout << "done: files under " << out << "\n";
}

}  // namespace

void addDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Run the main job on the embedded default data");
  auto out = std::make_shared<std::string>("demo-out");
  auto seed = std::make_shared<uint64_t>(1);
  cmd->add_option("--out", *out, "Output folder")->capture_default_str();
  cmd->add_option("--seed", *seed, "Seed of the synthetic scans and tasks")->capture_default_str();
  cmd->callback([=] { runDemo(*out, *seed); });
}

}  // namespace justask::app
