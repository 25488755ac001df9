// `justask tasks generate` and `justask dataset generate`.

#include <cstdio>
#include <iostream>
#include <memory>
#include <set>

#include "commands.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/navgraph/dataset.h"
#include "justask/navgraph/exploration.h"
#include "justask/navgraph/task_generator.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/ray_caster.h"

namespace justask::app {

using namespace justask::navgraph;

void addTasksCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("tasks", "R2R-style tasks");
  cmd->require_subcommand(1);
  auto* gen = cmd->add_subcommand("generate", "Sample paths on a scene's graph and write instructions for them");
  auto mesh = std::make_shared<std::string>();
  auto graphFile = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto opts = std::make_shared<TaskGenOptions>();
  auto yUp = std::make_shared<bool>(false);
  auto firstId = std::make_shared<int>(1);
  gen->add_option("--scene", *mesh, "Mesh of the scan (its _semantic.json or .house beside it gives rooms and objects)")->required();
  gen->add_option("--graph", *graphFile, "The scan's connectivity JSON")->required();
  gen->add_option("--out", *out, "R2R task file to write")->required();
  gen->add_option("--paths", opts->paths, "Paths to sample")->capture_default_str();
  gen->add_option("--seed", opts->seed, "Seed")->capture_default_str();
  gen->add_option("--first-path-id", *firstId, "path_id of the first task")->capture_default_str();
  gen->add_flag("--y-up", *yUp, "The mesh is y-up (habitat-style GLB)");
  gen->callback([=] {
    scene::LoadOptions lo;
    lo.yUp = *yUp;
    auto sc = scene::loadScene(*mesh, lo);
    auto graph = NavGraph::loadFile(*graphFile);
    const scene::RayCaster rays(sc);
    const auto tasks = generateTasks(*graph, *sc, rays, *opts, *firstId);
    TaskSet set;
    size_t instructions = 0;
    for (const auto& t : tasks) {
      instructions += t.task.instructions.size();
      set.add(t.task);
    }
    set.save(*out);
    std::printf("wrote %zu paths, %zu instructions to %s\n", tasks.size(), instructions, out->c_str());
  });

  auto* split = cmd->add_subcommand("split", "Split a new environment's tasks into T_a (explored) and T_b (evaluated)");
  auto in = std::make_shared<std::string>();
  auto kind = std::make_shared<std::string>("disjoint");
  auto outA = std::make_shared<std::string>();
  auto outB = std::make_shared<std::string>();
  auto seed = std::make_shared<uint64_t>(1);
  split->add_option("--tasks", *in, "R2R task file of the new environment")->required();
  split->add_option("--kind", *kind, "disjoint (T_a and T_b share no path) or random (instructions permuted)")
      ->capture_default_str();
  split->add_option("--seed", *seed, "Seed of the random split")->capture_default_str();
  split->add_option("--out-a", *outA, "T_a: the first 1500 episodes (64% of smaller splits)")->required();
  split->add_option("--out-b", *outB, "T_b: the rest")->required();
  split->callback([=] {
    const auto tasks = TaskSet::load(*in);
    const auto [a, b] = splitTasks(tasks, parseSplitKind(*kind), *seed);
    a.save(*outA);
    b.save(*outB);
    std::printf("%s split of %zu episodes: T_a %zu episodes (%zu paths) -> %s, T_b %zu episodes (%zu paths) -> %s\n",
                kind->c_str(), tasks.episodes().size(), a.episodes().size(), a.tasks().size(), outA->c_str(),
                b.episodes().size(), b.tasks().size(), outB->c_str());
  });

  auto* augment = cmd->add_subcommand("augment", "Training tasks from an interaction log: traversed paths with their instructions");
  auto log = std::make_shared<std::string>();
  auto graphs = std::make_shared<std::string>();
  auto augOut = std::make_shared<std::string>();
  auto size = std::make_shared<size_t>(0);
  augment->add_option("--log", *log, "Interaction log (JSON lines: `agent eval --log`, or a person's session)")->required();
  augment->add_option("--graphs", *graphs, "Connectivity folder: every step is checked to be an edge");
  augment->add_option("--size", *size, "Keep the first N usable episodes (0 = all)")->capture_default_str();
  augment->add_option("--out", *augOut, "R2R task file to write")->required();
  augment->callback([=] {
    const auto records = readInteractionLog(*log);
    std::unique_ptr<NavGraphSet> g;
    if (!graphs->empty()) {
      std::set<std::string> scans;
      for (const auto& r : records) scans.insert(r.scan);
      g = std::make_unique<NavGraphSet>(NavGraphSet::load(*graphs, {scans.begin(), scans.end()}));
    }
    const auto tasks = augmentedTasks(records, *size, g.get());
    if (*size > 0 && tasks.episodes().size() < *size) {
      throw InvalidArgument("--size " + std::to_string(*size) + ": the log " + *log + " has only " +
                            std::to_string(tasks.episodes().size()) + " usable episodes");
    }
    tasks.save(*augOut);
    std::printf("%zu of %zu logged episodes -> %s\n", tasks.episodes().size(), records.size(), augOut->c_str());
  });

  auto* sample = cmd->add_subcommand("sample", "Pre-exploration paths: new shortest paths in a new environment's scans");
  auto sGraphs = std::make_shared<std::string>();
  auto scansFrom = std::make_shared<std::string>();
  auto excludeFiles = std::make_shared<std::vector<std::string>>();
  auto sOut = std::make_shared<std::string>();
  auto so = std::make_shared<PathSampleOptions>();
  sample->add_option("--graphs", *sGraphs, "Connectivity folder")->required();
  sample->add_option("--scans-from", *scansFrom, "R2R task file whose scans are the new environment")->required();
  sample->add_option("--exclude", *excludeFiles, "R2R task files whose paths are never sampled (the evaluation tasks)");
  sample->add_option("--count", so->count, "Paths to sample, taken from the scans in turn")->required();
  sample->add_option("--seed", so->seed, "Seed")->capture_default_str();
  sample->add_option("--out", *sOut, "R2R task file to write (no instructions: `speaker describe` adds them)")->required();
  sample->callback([=] {
    const std::vector<std::string> scans = TaskSet::load(*scansFrom).scans();
    const auto graphs = NavGraphSet::load(*sGraphs, scans);
    TaskSet excluded;
    for (const auto& f : *excludeFiles) {
      const TaskSet ex = TaskSet::load(f, &graphs);
      for (const auto& t : ex.tasks()) excluded.add(t);
    }
    const auto paths = samplePaths(graphs, scans, *so, excluded);
    paths.save(*sOut);
    std::printf("%zu paths in %zu scans (none of the %zu excluded) -> %s\n", paths.tasks().size(), scans.size(),
                excluded.tasks().size(), sOut->c_str());
  });

  auto* filter = cmd->add_subcommand("filter", "Split a task file by scan (hold out houses as a new environment)");
  auto fIn = std::make_shared<std::string>();
  auto fScans = std::make_shared<std::vector<std::string>>();
  auto fOut = std::make_shared<std::string>();
  auto fRest = std::make_shared<std::string>();
  filter->add_option("--tasks", *fIn, "R2R task file")->required();
  filter->add_option("--scans", *fScans, "Scans to take (comma-separated)")->required()->delimiter(',');
  filter->add_option("--out", *fOut, "R2R task file of the tasks in those scans")->required();
  filter->add_option("--rest", *fRest, "R2R task file of the other tasks");
  filter->callback([=] {
    const auto tasks = TaskSet::load(*fIn);
    const std::set<std::string> take(fScans->begin(), fScans->end());
    std::set<std::string> present;
    TaskSet in, rest;
    for (const auto& t : tasks.tasks()) {
      present.insert(t.scan);
      (take.count(t.scan) ? in : rest).add(t);
    }
    std::string missing;
    for (const auto& s : take) {
      if (!present.count(s)) missing += (missing.empty() ? "" : ", ") + s;
    }
    if (in.tasks().empty()) throw InvalidArgument("--scans: no task of " + *fIn + " is in scans " + missing);
    if (!missing.empty()) std::fprintf(stderr, "note: no task of %s in scans %s\n", fIn->c_str(), missing.c_str());
    in.save(*fOut);
    if (!fRest->empty()) rest.save(*fRest);
    std::printf("%zu episodes in %zu scans -> %s; %zu others%s%s\n", in.episodes().size(), take.size(), fOut->c_str(),
                rest.episodes().size(), fRest->empty() ? "" : " -> ", fRest->c_str());
  });
}

void addDatasetCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("dataset", "Procedural datasets");
  cmd->require_subcommand(1);
  auto* gen = cmd->add_subcommand("generate", "Build a dataset of procedural houses (resumable)");
  auto opts = std::make_shared<DatasetOptions>();
  auto houses = std::make_shared<int>(30);
  auto unseen = std::make_shared<int>(-1);
  gen->add_option("--out", opts->out, "Output folder")->required();
  gen->add_option("--houses", *houses, "Houses in all (train + unseen)")->capture_default_str();
  gen->add_option("--unseen", *unseen, "Unseen houses (val_unseen + test); default a fifth, at least 2");
  gen->add_option("--extra-train-houses", opts->extraTrainHouses,
                  "More training houses, numbered after the unseen ones: the unseen houses and all tasks of "
                  "the --houses houses stay as without them")
      ->capture_default_str();
  gen->add_option("--paths", opts->pathsPerHouse, "Paths per house")->capture_default_str();
  gen->add_option("--seed", opts->seed, "Seed")->capture_default_str();
  gen->add_option("--threads", opts->threads, "Houses built in parallel (0 = all cores)")->capture_default_str();
  gen->callback([=] {
    const int u = *unseen >= 0 ? *unseen : std::max(2, (*houses + 2) / 5);
    if (*houses - u < 1) {
      throw InvalidArgument("--houses " + std::to_string(*houses) + " leaves no training house after " +
                            std::to_string(u) + " unseen ones");
    }
    DatasetOptions o = *opts;
    o.trainHouses = *houses - u;
    o.unseenHouses = u;
    std::cout << formatDatasetSummary(generateDataset(o));
  });
}

}  // namespace justask::app
