// `justask bench features`: OpenCV DNN vs libtorch images/s and end-to-end viewpoints/s
// (bench/feature_bench.h).

#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "justask/bench/feature_bench.h"
#include "justask/bench/ranks_bench.h"
#include "justask/core/error.h"

namespace justask::app {

void addFeatureBenchCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "features", "CNN images/s (OpenCV DNN vs libtorch; default CNN and a ResNet-50-sized net) and render + CNN "
                  "viewpoints/s");
  auto opts = std::make_shared<bench::FeatureBenchOptions>();
  auto json = std::make_shared<std::string>();
  auto noResnet = std::make_shared<bool>(false);
  cmd->add_option("--seconds", opts->seconds, "Measuring time per figure")->capture_default_str();
  cmd->add_option("--model", opts->model, "Default CNN ONNX (default: the shipped one)");
  cmd->add_option("--dataset", opts->dataset, "Dataset for the end-to-end figure (default: 3 generated houses)");
  cmd->add_option("--threads", opts->threads, "OpenCV / torch / Embree threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--viewpoints", opts->endToEndViewpoints, "Viewpoints per end-to-end figure")->capture_default_str();
  cmd->add_flag("--no-resnet", *noResnet, "Skip the ResNet-50-sized net");
  cmd->add_option("--store-viewpoints", opts->storeViewpoints,
                  "Viewpoints of the generated full-size store (0 = skip; it needs about 9 GB of temporary disk)")
      ->capture_default_str();
  cmd->add_option("--store-dim", opts->storeDim, "Feature size of that store")->capture_default_str();
  cmd->add_option("--json", *json, "Write the figures as JSON");
  cmd->callback([=] {
    opts->resnet = !*noResnet;
    const BenchReport r = bench::runFeatureBench(*opts);
    r.print(std::cout);
    if (!json->empty()) r.writeJson(*json);
  });
}

void addRanksBenchCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "ranks", "Sharded features (viewpoints/s) and data-parallel agent training (s/iteration) with 1, 2, ... ranks "
               "under mpirun (docs/SCALING.md)");
  auto opts = std::make_shared<bench::RanksBenchOptions>();
  auto json = std::make_shared<std::string>();
  auto list = std::make_shared<std::string>("1,2");
  cmd->add_option("--ranks", *list, "Rank counts, starting with 1")->capture_default_str();
  cmd->add_option("--dataset", opts->dataset, "Dataset (default: 6 + 2 generated houses)");
  cmd->add_option("--program", opts->program, "The justask every rank runs (default: this one)");
  cmd->add_option("--cores", opts->cores, "Cores shared by the ranks (0 = this machine's)")->capture_default_str();
  cmd->add_option("--width", opts->width, "Feature views' width, pixels")->capture_default_str();
  cmd->add_option("--height", opts->height, "Feature views' height, pixels")->capture_default_str();
  cmd->add_option("--batch", opts->batch, "Training batch (split over the ranks)")->capture_default_str();
  cmd->add_option("--hidden", opts->hidden, "Agent hidden size")->capture_default_str();
  cmd->add_option("--iterations", opts->iterations, "Timed training iterations")->capture_default_str();
  cmd->add_option("--json", *json, "Write the figures as JSON");
  cmd->callback([=] {
    opts->ranks.clear();
    std::stringstream in(*list);
    for (std::string item; std::getline(in, item, ',');) {
      try {
        size_t used = 0;
        opts->ranks.push_back(std::stoi(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw InvalidArgument("bench ranks: --ranks: '" + item + "' is not a rank count");
      }
    }
    const BenchReport r = bench::runRanksBench(*opts);
    r.print(std::cout);
    if (!json->empty()) r.writeJson(*json);
  });
}

}  // namespace justask::app
