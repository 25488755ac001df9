// `justask bench features`: OpenCV DNN vs libtorch images/s and end-to-end viewpoints/s
// (bench/feature_bench.h).

#include <iostream>
#include <memory>

#include "commands.h"
#include "justask/bench/feature_bench.h"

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
  cmd->add_option("--json", *json, "Write the figures as JSON");
  cmd->callback([=] {
    opts->resnet = !*noResnet;
    const BenchReport r = bench::runFeatureBench(*opts);
    r.print(std::cout);
    if (!json->empty()) r.writeJson(*json);
  });
}

}  // namespace justask::app
