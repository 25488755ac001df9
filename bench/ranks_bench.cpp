#include "justask/bench/ranks_bench.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "justask/bench/scratch_dir.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/timer.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/tasks/dataset.h"

namespace justask::bench {

namespace {

namespace fs = std::filesystem;

/// Runs `args` (argv[0] looked up on PATH) with stdout and stderr into `log`; wall seconds.
/// A failure throws Error with the command and the log's last lines.
double runTimed(const std::vector<std::string>& args, const std::string& log) {
  std::string line;
  for (const auto& a : args) line += (line.empty() ? "" : " ") + a;
  Stopwatch clock;
  const pid_t pid = ::fork();
  if (pid < 0) throw Error("bench ranks: cannot start " + line);
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot run %s\n", argv[0]);
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const double seconds = clock.seconds();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string text = fs::exists(log) ? readFile(log) : "";
    if (text.size() > 2000) text = "..." + text.substr(text.size() - 2000);
    throw Error("bench ranks: `" + line + "` failed (" +
                (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status)) : std::string("killed")) + "):\n" +
                text);
  }
  return seconds;
}

}  // namespace

BenchReport runRanksBench(const RanksBenchOptions& o) {
  if (o.ranks.empty() || o.ranks.front() != 1)
    throw InvalidArgument("bench ranks: --ranks must start with 1 (the figures are ratios to one process)");
  for (int n : o.ranks)
    if (n < 1 || n > 1024) throw InvalidArgument("bench ranks: rank count " + std::to_string(n) + " is not in [1, 1024]");
  if (o.iterations < 2 || o.warmup < 0) throw InvalidArgument("bench ranks: --iterations must be at least 2");
  const std::string self = o.program.empty() ? fs::read_symlink("/proc/self/exe").string() : o.program;
  const int cores = o.cores > 0 ? o.cores : int(std::max(1u, std::thread::hardware_concurrency()));
  BenchReport r("ranks");
  const ScratchDir scratch("justask_ranks_bench_");
  const std::string& tmp = scratch.path();

  std::string dataset = o.dataset;
  if (dataset.empty()) {
    tasks::DatasetOptions d;
    d.out = dataset = joinPath(tmp, "dataset");
    d.trainHouses = 6;
    d.unseenHouses = 2;
    d.pathsPerHouse = 2;
    d.seed = 9;
    d.progress = false;
    tasks::generateDataset(d);
  }
  const auto graphs = navgraph::NavGraphSet::load(joinPath(dataset, "connectivity"));
  size_t viewpoints = 0;
  for (int s = 0; s < graphs.size(); ++s) viewpoints += size_t(graphs.at(s).size());
  r.setting("dataset", o.dataset.empty() ? "6 + 2 generated procedural houses (seed 9)" : dataset);
  r.setting("viewpoints", std::to_string(viewpoints));
  r.setting("cores", std::to_string(cores) + " (threads per rank: cores / ranks, at least 1)");
  r.setting("launcher", "mpirun --bind-to none (start-up included in the features figure)");

  auto launch = [&](int n, std::vector<std::string> args) {
    if (n == 1) return args;
    std::vector<std::string> cmd = {"mpirun", "--bind-to", "none", "-np", std::to_string(n)};
    if (::geteuid() == 0) cmd.push_back("--allow-run-as-root");
    if (n > cores) cmd.push_back("--oversubscribe");
    cmd.insert(cmd.end(), args.begin(), args.end());
    return cmd;
  };
  const std::string view = std::to_string(o.width) + "x" + std::to_string(o.height);

  // Sharded features: every rank one CNN thread and its share of the renderer's.
  double one = 0;
  std::string oneBytes;
  for (int n : o.ranks) {
    const std::string out = joinPath(tmp, "features_" + std::to_string(n) + ".h5");
    const std::string threads = std::to_string(std::max(1, cores / n));
    const double s = runTimed(launch(n, {self, "features", "--dataset", dataset, "--out", out, "--threads", "1",
                                         "--render-threads", threads, "--width", std::to_string(o.width), "--height",
                                         std::to_string(o.height), "--no-progress"}),
                              joinPath(tmp, "features.log"));
    const double rate = double(viewpoints) / s;
    const std::string bytes = readFile(out);
    if (n == 1) one = rate, oneBytes = bytes;
    r.add("features " + std::to_string(n) + " rank(s)", rate, "viewpoints/s",
          view + " views, default CNN, HDF5; " + (bytes == oneBytes ? "same bytes as one process" : "OTHER BYTES"));
    if (n > 1) r.add("features " + std::to_string(n) + " ranks / 1", rate / one, "x", "");
    if (n > 1) fs::remove(out);
  }

  // Data-parallel training on those features: median seconds per iteration after the warm-up.
  const std::string features = joinPath(tmp, "features_1.h5");
  const std::string vocab = joinPath(tmp, "vocab.txt");
  runTimed({self, "vocab", "--tasks", joinPath(dataset, "tasks/R2R_train.json"), "--min-count", "1", "--out", vocab},
           joinPath(tmp, "vocab.log"));
  double oneIt = 0;
  for (int n : o.ranks) {
    if (o.batch % n != 0) continue;
    const std::string out = joinPath(tmp, "train_" + std::to_string(n));
    runTimed(launch(n, {self, "agent", "train", "--graphs", joinPath(dataset, "connectivity"), "--vocab", vocab,
                        "--features", features, "--train", joinPath(dataset, "tasks/R2R_train.json"), "--batch",
                        std::to_string(o.batch), "--hidden", std::to_string(o.hidden), "--iterations",
                        std::to_string(o.warmup + o.iterations), "--threads", std::to_string(std::max(1, cores / n)),
                        "--quiet", "--out", out}),
             joinPath(tmp, "train.log"));
    std::vector<double> t;
    std::ifstream in(joinPath(out, "log.jsonl"));
    for (std::string line; std::getline(in, line);) t.push_back(nlohmann::json::parse(line).at("seconds").get<double>());
    std::vector<double> steps;
    for (size_t k = size_t(o.warmup) + 1; k < t.size(); ++k) steps.push_back(t[k] - t[k - 1]);
    if (steps.empty()) throw Error("bench ranks: " + out + "/log.jsonl has too few iterations");
    std::sort(steps.begin(), steps.end());
    const double median = steps[steps.size() / 2];
    if (n == 1) oneIt = median;
    r.add("agent train " + std::to_string(n) + " rank(s)", median, "s/iteration",
          "batch " + std::to_string(o.batch) + ", hidden " + std::to_string(o.hidden) + ", " +
              std::to_string(std::max(1, cores / n)) + " thread(s) per rank; median of " + std::to_string(steps.size()) +
              " iterations (range " + std::to_string(steps.front()).substr(0, 5) + "-" +
              std::to_string(steps.back()).substr(0, 5) + ")");
    if (n > 1) r.add("agent train " + std::to_string(n) + " ranks speed-up", oneIt / median, "x", "");
  }
  return r;
}

}  // namespace justask::bench
