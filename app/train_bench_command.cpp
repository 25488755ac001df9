// `justask bench train`: training iterations/s and peak memory (bench/train_bench.h).

#include <iostream>
#include <memory>
#include <unistd.h>

#include "commands.h"
#include "justask/bench/train_bench.h"
#include "justask/core/error.h"

namespace justask::app {

void addTrainBenchCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("train", "Training iterations/s and peak memory: batch 64, EnvDrop sizes, 2048-d / 512-d / blind");
  auto o = std::make_shared<bench::TrainBenchOptions>();
  auto only = std::make_shared<int>(-1);
  auto json = std::make_shared<std::string>();
  cmd->add_option("--graphs", o->graphs, "Connectivity folder")->required();
  cmd->add_option("--vocab", o->vocab, "Vocabulary (train_vocab.txt)")->required();
  cmd->add_option("--tasks", o->tasks, "R2R task file (e.g. R2R_train.json)")->required();
  cmd->add_option("--scans", o->scans, "Use the episodes of this many scans (61: R2R's training scans)")
      ->capture_default_str();
  cmd->add_flag("--in-memory", [o](int64_t) { o->mapped = false; },
                "Hold the random features in memory instead of a memory-mapped float32 HDF5 store");
  cmd->add_option("--batch", o->batch, "Batch size")->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "Untimed iterations first")->capture_default_str();
  cmd->add_option("--iterations", o->iterations, "Timed iterations")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Torch and OpenBLAS threads")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed")->capture_default_str();
  cmd->add_option("--json", *json, "Write the figures as JSON");
  cmd->add_option("--only", *only, "Run one feature size in this process (used by the benchmark itself)");
  cmd->callback([=] {
    if (o->iterations < 1) throw InvalidArgument("--iterations must be >= 1");
    if (*only >= 0) {
      std::cout << bench::formatRow(bench::runTrainBenchOne(*o, *only)) << std::endl;
      return;
    }
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) throw IoError("bench train: cannot find the justask binary (/proc/self/exe)");
    o->self.assign(self, size_t(n));
    const BenchReport r = bench::runTrainBench(*o);
    r.print(std::cout);
    if (!json->empty()) r.writeJson(*json);
  });
}

}  // namespace justask::app
