#include "justask/bench/train_bench.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <memory>
#include <random>
#include <set>
#include <sstream>

#include "justask/agent/nav_env.h"
#include "justask/core/blas_kernels.h"
#include "justask/core/error.h"
#include "justask/features/feature_store.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/tokenizer.h"
#include "justask/train/train_bench.h"

namespace justask::bench {

namespace {

// A /proc/self/status field in MiB (VmRSS, VmHWM).
double procStatusMiB(const std::string& field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field + ":", 0) == 0) return std::atof(line.c_str() + field.size() + 1) / 1024.0;
  }
  return 0;
}

}  // namespace

std::string formatRow(const TrainBenchRow& r) {
  std::ostringstream s;
  s.precision(9);
  s << "TRAINBENCH " << r.dim << " " << r.secondsPerIteration << " " << r.decoderSteps << " " << r.peakMiB << " "
    << r.featureMiB << " " << r.trainingMiB << " " << r.minSeconds << " " << r.maxSeconds << " "
    << r.cpuSecondsPerIteration << " " << r.peakAnonMiB;
  return s.str();
}

TrainBenchRow parseRow(const std::string& line) {
  std::istringstream s(line);
  std::string tag;
  TrainBenchRow r;
  s >> tag >> r.dim >> r.secondsPerIteration >> r.decoderSteps >> r.peakMiB >> r.featureMiB >> r.trainingMiB >>
      r.minSeconds >> r.maxSeconds >> r.cpuSecondsPerIteration >> r.peakAnonMiB;
  if (tag != "TRAINBENCH" || !s) throw FormatError("bench train child", "output", "unexpected line '" + line + "'");
  return r;
}

TrainBenchRow runTrainBenchOne(const TrainBenchOptions& o, int dim) {
  const auto all = tasks::TaskSet::load(o.tasks);
  // The episodes of the first `scans` scans.
  std::set<std::string> scans;
  tasks::TaskSet tasks;
  for (const auto& t : all.tasks()) {
    if (!scans.count(t.scan) && int(scans.size()) >= o.scans) continue;
    scans.insert(t.scan);
    tasks.add(t);
  }
  auto graphs = std::make_shared<const navgraph::NavGraphSet>(
      navgraph::NavGraphSet::load(o.graphs, {scans.begin(), scans.end()}));
  const auto vocab = tasks::Vocab::load(o.vocab);
  auto store = std::make_shared<features::FeatureStore>();
  if (dim > 0) {
    std::mt19937 rng(uint32_t(o.seed));
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    features::FeatureStore made;
    for (int s = 0; s < graphs->size(); ++s) {
      const auto& g = graphs->at(s);
      for (int v = 0; v < g.size(); ++v) {
        features::ViewpointFeatures f;
        f.scan = g.scan();
        f.viewpoint = g.viewpoint(v).id;
        f.data.resize(size_t(36) * size_t(dim));
        for (auto& x : f.data) x = u(rng);
        made.put(std::move(f));
      }
    }
    if (o.mapped) {
      // As training reads a real store: written, then opened (mapped); the file unlinked at once
      // (the mapping keeps it until the process ends).
      const std::string file = (std::filesystem::temp_directory_path() /
                                ("justask_train_bench_" + std::to_string(::getpid()) + ".h5"))
                                   .string();
      features::writeHdf5(made, file, features::Precision::Float32);
      made = features::FeatureStore();
      *store = features::readHdf5(file);
      std::filesystem::remove(file);
    } else {
      *store = std::move(made);
    }
  }
  // The peaks below are training's: the memory that made the random values goes back to the
  // OS, and the kernel's high-water mark starts again from here ("5" to clear_refs).
  ::malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
  train::TrainData data;
  data.world.graphs = graphs;
  data.world.candidates = std::make_shared<const navgraph::CandidateIndex>(graphs);
  if (dim > 0) data.world.features = agent::ViewFeatureTable(*store, *graphs);
  data.trainTasks = &tasks;
  data.train = agent::prepareEpisodes(tasks, *graphs, vocab);
  train::TrainConfig c;
  c.model.vocabSize = vocab.size();
  c.model.featureSize = dim;
  c.batchSize = o.batch;
  c.threads = o.threads;
  c.seed = o.seed;
  TrainBenchRow r;
  r.dim = dim;
  r.featureMiB = double(store->size()) * 36.0 * dim * 4.0 / (1024.0 * 1024.0);
  const double before = procStatusMiB("VmRSS");
  // The peak of the anonymous memory (the kernel keeps no high-water mark of it): sampled.
  std::atomic<bool> done{false};
  double peakAnon = procStatusMiB("RssAnon");
  std::thread sampler([&] {
    while (!done.load()) {
      peakAnon = std::max(peakAnon, procStatusMiB("RssAnon"));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  train::TrainTiming t;
  try {
    t = train::timeTrainingIterations(c, data, o.warmup, o.iterations);
  } catch (...) {
    done = true;
    sampler.join();
    throw;
  }
  done = true;
  sampler.join();
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  r.secondsPerIteration = median(t.wallSeconds);
  r.cpuSecondsPerIteration = median(t.cpuSeconds);
  if (!t.wallSeconds.empty()) {
    r.minSeconds = *std::min_element(t.wallSeconds.begin(), t.wallSeconds.end());
    r.maxSeconds = *std::max_element(t.wallSeconds.begin(), t.wallSeconds.end());
  }
  r.decoderSteps = t.meanDecoderSteps;
  r.peakMiB = procStatusMiB("VmHWM");
  r.peakAnonMiB = std::max(peakAnon, procStatusMiB("RssAnon"));
  r.trainingMiB = r.peakMiB - before;
  return r;
}

BenchReport runTrainBench(const TrainBenchOptions& o) {
  BenchReport report("train");
  report.setting("tasks", o.tasks);
  report.setting("batch", std::to_string(o.batch));
  const char* wait = std::getenv("OMP_WAIT_POLICY");
  report.setting("threads", std::to_string(o.threads) + " (torch and OpenBLAS; OMP_WAIT_POLICY " +
                                (wait != nullptr ? std::string(wait) : std::string("unset")) + ")");
  report.setting("scans", std::to_string(o.scans) + " (random features for every viewpoint, " +
                              (o.mapped ? "a float32 HDF5 store, memory-mapped" : "held in memory") + ")");
  report.setting("iterations timed", std::to_string(o.iterations) + " (after " + std::to_string(o.warmup) + " warm-up)");
  report.setting("BLAS kernels", blasDescription() + " (justask doctor; JUSTASK_BLAS=keep keeps OPENBLAS_CORETYPE)");
  report.setting("model", "EnvDrop sizes: embedding 256, BiLSTM 2x256, decoder 512, action 64, dropout 0.5/0.3");
  // One input size in a child process (its peak memory its own).
  auto child = [&](int dim, int threads) {
    std::ostringstream cmd;
    cmd << "'" << o.self << "' bench train --only " << dim << " --graphs '" << o.graphs << "' --vocab '" << o.vocab
        << "' --tasks '" << o.tasks << "' --scans " << o.scans << " --batch " << o.batch << " --warmup " << o.warmup
        << " --iterations " << o.iterations << " --threads " << threads << " --seed " << o.seed
        << (o.mapped ? "" : " --in-memory");
    std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.str().c_str(), "r"), pclose);
    if (!p) throw IoError("bench train: cannot run " + cmd.str());
    std::string out;
    char buf[4096];
    while (fgets(buf, sizeof buf, p.get())) out += buf;
    const int rc = pclose(p.release());
    if (rc != 0) throw IoError("bench train: child for dim " + std::to_string(dim) + " failed: " + out);
    const auto pos = out.find("TRAINBENCH");
    if (pos == std::string::npos) throw FormatError("bench train child", "output", out);
    return parseRow(out.substr(pos, out.find('\n', pos) - pos));
  };
  double firstOneThread = 0;
  for (int dim : o.dims) {
    const TrainBenchRow r = child(dim, o.threads);
    if (firstOneThread == 0) firstOneThread = r.secondsPerIteration;
    const std::string name = dim == 0 ? "blind" : std::to_string(dim) + "-d";
    auto f3 = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%.3f", v);
      return std::string(b);
    };
    report.add(name + " s/iteration", r.secondsPerIteration, "s",
               "median of " + std::to_string(o.iterations) + " (range " + f3(r.minSeconds) + "-" + f3(r.maxSeconds) +
                   "); CPU " + f3(r.cpuSecondsPerIteration) + " s; decoder steps per episode " +
                   std::to_string(r.decoderSteps).substr(0, 4));
    report.add(name + " iterations/s", r.secondsPerIteration > 0 ? 1.0 / r.secondsPerIteration : 0, "it/s");
    report.add(name + " peak memory", r.peakMiB, "MiB",
               "resident, with the store's pages read; feature store " + std::to_string(int(r.featureMiB)) +
                   " MiB; training " + std::to_string(int(r.trainingMiB)) + " MiB");
    report.add(name + " peak anonymous memory", r.peakAnonMiB, "MiB",
               o.mapped ? "what the OS cannot page out to the store file (sampled every 20 ms)"
                        : "the store held in memory (sampled every 20 ms)");
  }
  // Two threads against one, on the first input size.
  if (o.threads == 1 && !o.dims.empty() && firstOneThread > 0) {
    const int dim = o.dims.front();
    const std::string name = dim == 0 ? "blind" : std::to_string(dim) + "-d";
    const TrainBenchRow two = child(dim, 2);
    report.add(name + " two threads s/iteration", two.secondsPerIteration, "s",
               "median; CPU " + std::to_string(two.cpuSecondsPerIteration).substr(0, 5) + " s");
    report.add(name + " two threads / one", two.secondsPerIteration > 0 ? firstOneThread / two.secondsPerIteration : 0,
               "x", "goal: >= 1.7");
  }
  return report;
}

}  // namespace justask::bench
