// `justask cnn train`: trains the default CNN on views of a dataset's training houses, reports
// its accuracy on the unseen houses and exports it to ONNX (+ a JSON sidecar).
// `justask cnn check`: runs the ONNX checker on a model file.

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "justask/core/ranks.h"
#include "justask/agent/onnx_export.h"
#include "justask/train/cnn_train.h"

namespace justask::app {

void addCnnCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("cnn", "The default CNN: train it (libtorch) and export it to ONNX");
  cmd->require_subcommand(1);
  auto* tr = cmd->add_subcommand("train", "Train the default CNN on a dataset's training houses; ONNX + JSON out");
  auto o = std::make_shared<train::CnnTrainOptions>();
  tr->add_option("--dataset", o->dataset, "Dataset folder made by `justask dataset generate`")->required();
  tr->add_option("--out", o->out, "ONNX file to write (the sidecar .json goes next to it)")->required();
  tr->add_option("--views", o->viewsPerViewpoint, "Random views of the 36 per viewpoint")->capture_default_str();
  tr->add_option("--epochs", o->epochs, "Epochs")->capture_default_str();
  tr->add_option("--batch", o->batch, "Batch size")->capture_default_str();
  tr->add_option("--lr", o->lr, "Adam learning rate (cosine decay)")->capture_default_str();
  tr->add_option("--crop", o->trainCrop, "Random training crops of this side (0 = whole views)")->capture_default_str();
  tr->add_option("--seed", o->seed, "Seed (views, initialisation, order)")->capture_default_str();
  tr->add_option("--threads", o->threads, "Torch and OpenBLAS threads (0 = their own defaults)")->capture_default_str();
  tr->add_option("--max-viewpoints", o->maxViewpointsPerScan, "Viewpoints per scan at most (0 = all)")
      ->capture_default_str();
  tr->add_flag("--resume", o->resume, "Go on from the per-epoch checkpoint <out>.checkpoint.pt (same settings)");
  tr->callback([o] {
    std::ostringstream c;
    c << "justask cnn train --dataset " << o->dataset << " --out " << o->out << " --views " << o->viewsPerViewpoint
      << " --epochs " << o->epochs << " --batch " << o->batch << " --lr " << o->lr << " --crop " << o->trainCrop << " --seed " << o->seed;
    if (o->maxViewpointsPerScan) c << " --max-viewpoints " << o->maxViewpointsPerScan;
    o->command = c.str();
    const auto r = train::trainDefaultCnn(*o);
    if (ranks().rank == 0) std::cout << train::formatCnnTrainResult(r);  // mpirun: rank 0 speaks for the job
  });

  auto* check = cmd->add_subcommand("check", "Run the ONNX checker (libonnx) on a model file");
  auto path = std::make_shared<std::string>();
  check->add_option("model", *path, "ONNX file")->required();
  check->callback([path] {
    agent::checkOnnxFile(*path);
    std::printf("%s: passes the ONNX checker\n", path->c_str());
  });
}

}  // namespace justask::app
