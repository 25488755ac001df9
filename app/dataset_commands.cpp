// `justask tasks generate` and `justask dataset generate`.

#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/navgraph/dataset.h"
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
