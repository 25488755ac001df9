// `justask tasks generate|split|augment|sample|filter` and `justask dataset generate`
// (tasks/task_files.h and tasks/dataset.h do the work).

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <set>

#include "commands.h"
#include "justask/core/error.h"
#include "justask/core/string_util.h"
#include "justask/tasks/dataset.h"
#include "justask/tasks/task_files.h"

namespace justask::app {

using namespace justask::tasks;

namespace {

void addGenerate(CLI::App* cmd) {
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
    const TaskSet set = generateTaskSet(*mesh, *graphFile, *opts, *firstId, *yUp);
    set.save(*out);
    std::printf("wrote %zu paths, %zu instructions to %s\n", set.tasks().size(), set.episodes().size(), out->c_str());
  });
}

void addSplit(CLI::App* cmd) {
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
}

void addAugment(CLI::App* cmd) {
  auto* augment = cmd->add_subcommand("augment", "Training tasks from an interaction log: traversed paths with their instructions");
  auto log = std::make_shared<std::string>();
  auto graphs = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto size = std::make_shared<size_t>(0);
  augment->add_option("--log", *log, "Interaction log (JSON lines: `agent eval --log`, or a person's session)")->required();
  augment->add_option("--graphs", *graphs, "Connectivity folder: every step is checked to be an edge");
  augment->add_option("--size", *size, "Keep the first N usable episodes (0 = all)")->capture_default_str();
  augment->add_option("--out", *out, "R2R task file to write")->required();
  augment->callback([=] {
    const auto a = augmentedTaskSet(*log, *graphs, *size);
    a.tasks.save(*out);
    std::printf("%zu of %zu logged episodes -> %s\n", a.tasks.episodes().size(), a.loggedEpisodes, out->c_str());
  });
}

void addSample(CLI::App* cmd) {
  auto* sample = cmd->add_subcommand("sample", "Pre-exploration paths: new shortest paths in a new environment's scans");
  auto graphs = std::make_shared<std::string>();
  auto scansFrom = std::make_shared<std::string>();
  auto excludeFiles = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto so = std::make_shared<PathSampleOptions>();
  sample->add_option("--graphs", *graphs, "Connectivity folder")->required();
  sample->add_option("--scans-from", *scansFrom, "R2R task file whose scans are the new environment")->required();
  sample->add_option("--exclude", *excludeFiles, "R2R task files whose paths are never sampled (the evaluation tasks)");
  sample->add_option("--count", so->count, "Paths to sample, taken from the scans in turn")->required();
  sample->add_option("--seed", so->seed, "Seed")->capture_default_str();
  sample->add_option("--out", *out, "R2R task file to write (no instructions: `speaker describe` adds them)")->required();
  sample->callback([=] {
    const auto s = sampledTaskSet(*graphs, *scansFrom, *excludeFiles, *so);
    s.paths.save(*out);
    std::printf("%zu paths in %zu scans (none of the %zu excluded) -> %s\n", s.paths.tasks().size(), s.scans,
                s.excluded, out->c_str());
  });
}

void addFilter(CLI::App* cmd) {
  auto* filter = cmd->add_subcommand("filter", "Split a task file by scan (hold out houses as a new environment)");
  auto in = std::make_shared<std::string>();
  auto scans = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto rest = std::make_shared<std::string>();
  filter->add_option("--tasks", *in, "R2R task file")->required();
  filter->add_option("--scans", *scans, "Scans to take (comma-separated)")->required()->delimiter(',');
  filter->add_option("--out", *out, "R2R task file of the tasks in those scans")->required();
  filter->add_option("--rest", *rest, "R2R task file of the other tasks");
  filter->callback([=] {
    const auto f = filterByScans(TaskSet::load(*in), *in, *scans);
    if (!f.missing.empty()) {
      std::fprintf(stderr, "note: no task of %s in scans %s\n", in->c_str(), joinList(f.missing).c_str());
    }
    f.in.save(*out);
    if (!rest->empty()) f.rest.save(*rest);
    std::printf("%zu episodes in %zu scans -> %s; %zu others%s%s\n", f.in.episodes().size(),
                std::set<std::string>(scans->begin(), scans->end()).size(), out->c_str(), f.rest.episodes().size(),
                rest->empty() ? "" : " -> ", rest->c_str());
  });
}

}  // namespace

void addTasksCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("tasks", "R2R-style tasks");
  cmd->require_subcommand(1);
  addGenerate(cmd);
  addSplit(cmd);
  addAugment(cmd);
  addSample(cmd);
  addFilter(cmd);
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
