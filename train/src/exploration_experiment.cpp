#include "justask/train/exploration_experiment.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "justask/agent/model_io.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/ranks.h"
#include "justask/train/experiments.h"
#include "justask/train/speaker_trainer.h"

namespace justask::train {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// trainAgent writes last.pt only when a run ends (its iterations done or its time up).
bool finishedRun(const std::string& run) { return fs::exists(joinPath(run, "last.pt")); }

/// The first `n` tasks of `all` (each with one instruction: one episode per task).
tasks::TaskSet firstTasks(const tasks::TaskSet& all, size_t n) {
  tasks::TaskSet out;
  for (size_t i = 0; i < n && i < all.tasks().size(); ++i) out.add(all.tasks()[i]);
  return out;
}

json evaluateOnTb(agent::EnvDropModel& model, const AgentWorld& world, const std::vector<agent::EnvEpisode>& eps,
                  const tasks::TaskSet& tb, uint64_t seed) {
  EvalOptions o;
  o.seed = seed;
  model->eval();
  return resultRow(o, 0, evaluateAgent(model, world, eps, tb, o).summary);
}

}  // namespace

std::vector<std::string> parseExplorationMethods(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string m; std::getline(ss, m, ',');) {
    if (m != "hge" && m != "hge_il" && m != "pre") {
      throw InvalidArgument("--methods: unknown method '" + m + "' (hge, hge_il or pre)");
    }
    out.push_back(m);
  }
  if (out.empty()) throw InvalidArgument("--methods: no method given");
  return out;
}

json explorationExperiment(const ExplorationOptions& o, const ExplorationInputs& in, const tasks::TaskSet& newEnv,
                           const std::string& runs, bool progress) {
  if (o.sizes.empty()) throw InvalidArgument("exploration: no sizes given");
  fs::create_directories(runs);
  const auto& graphs = *in.world.graphs;
  const auto& vocab = *in.vocab;

  // 1. T_a / T_b.
  const auto [ta, tb] = tasks::splitTasks(newEnv, o.split, o.seed);
  if (ta.episodes().empty() || tb.episodes().empty())
    throw InvalidArgument("exploration: the new environment's " + std::to_string(newEnv.tasks().size()) + " task(s) (" +
                          std::to_string(newEnv.episodes().size()) + " instructions) leave " +
                          (ta.episodes().empty() ? "T_a" : "T_b") + " empty with --kind " +
                          tasks::splitKindName(o.split) + ": give more tasks");
  ta.save(joinPath(runs, "Ta.json"));
  tb.save(joinPath(runs, "Tb.json"));
  const auto tbEpisodes = agent::prepareEpisodes(tb, graphs, vocab, o.fineTune.model.maxInstructionLength);
  in.world.features.requireScans(tbEpisodes);

  // 2. The asking agent explores T_a.
  const std::string logFile = joinPath(runs, "exploration.jsonl");
  std::vector<tasks::InteractionRecord> log;
  if (!o.interactionLog.empty()) {
    log = tasks::readInteractionLog(o.interactionLog);
    for (size_t i = 0; i < log.size(); ++i) {
      if (!ta.find(log[i].instrId)) {
        throw FormatError(o.interactionLog, "line " + std::to_string(i + 1),
                          "episode '" + log[i].instrId + "' is not one of T_a's (serve " + joinPath(runs, "Ta.json") +
                              " to the people who answer)");
      }
    }
    tasks::writeInteractionLog(logFile, log);
  } else if (fs::exists(logFile)) {
    log = tasks::readInteractionLog(logFile);
  } else {
    const auto taEpisodes = agent::prepareEpisodes(ta, graphs, vocab, in.asa->config().maxInstructionLength);
    in.world.features.requireScans(taEpisodes);
    EvalOptions eo;
    eo.policy = Policy::ASA;
    eo.noise = o.exploreNoise;
    eo.seed = o.seed;
    agent::EnvDropModel asa = in.asa;  // a module holder: the same weights
    asa->eval();
    log = interactionLog(evaluateAgent(asa, in.world, taEpisodes, ta, eo), ta, "asa");
    tasks::writeInteractionLog(logFile, log);
  }
  size_t reached = 0, questions = 0;
  for (const auto& r : log) {
    reached += r.reachedGoal.value_or(false);
    questions += r.questions.size();
  }

  // 3. The two kinds of augmented data.
  const tasks::TaskSet hgeAll = tasks::augmentedTasks(log, 0, &graphs);
  hgeAll.save(joinPath(runs, "hge_tasks.json"));
  // Sizes above the usable HGE episodes become that number, so both methods always train on
  // equally many episodes.
  const size_t available = hgeAll.tasks().size();
  if (available == 0) throw InvalidArgument("exploration: no usable episode in " + logFile + " (none reached the goal)");
  std::vector<size_t> sizes, clamped;
  for (size_t s : o.sizes) {
    if (s > available) clamped.push_back(s);
    sizes.push_back(std::min(s, available));
  }
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  const size_t largest = sizes.back();
  const bool wantPre = std::find(o.methods.begin(), o.methods.end(), "pre") != o.methods.end();
  tasks::TaskSet preAll;
  const std::string preFile = joinPath(runs, "pre_tasks.json");
  if (wantPre) {
    if (fs::exists(preFile)) preAll = tasks::TaskSet::load(preFile, &graphs);
    if (preAll.tasks().size() < largest) {
      tasks::PathSampleOptions po;
      po.count = largest;
      po.seed = o.seed;
      agent::Speaker speaker = in.speaker;  // a module holder: the same weights
      preAll = describedTasks(speaker, in.world, tasks::samplePaths(graphs, tb.scans(), po, newEnv), vocab);
      preAll.save(preFile);
    }
  }

  json result = {{"experiment", "exploration"},
                 {"split_kind", tasks::splitKindName(o.split)},
                 {"ta_episodes", ta.episodes().size()},
                 {"tb_episodes", tb.episodes().size()},
                 {"exploration",
                  {{"episodes", log.size()},
                   {"reached", reached},
                   {"usable", hgeAll.tasks().size()},
                   {"questions", log.empty() ? 0.0 : double(questions) / double(log.size())},
                   {"noise", o.exploreNoise}}},
                 {"hge_available", available},
                 {"clamped_sizes", clamped},
                 {"iterations", o.fineTune.iterations},
                 {"seed", o.seed}};
  json rows = json::array();

  // 5. The fine-tuning runs (mpirun: spread over the ranks, each trained by its rank alone;
  // steps 1-4 above ran on every rank: deterministic, their files written atomically), then
  // the base agent on T_b and each fine-tuned agent (rank 0).
  std::vector<std::pair<size_t, std::string>> jobs;  // size, method
  for (size_t size : sizes)
    for (const auto& m : o.methods) jobs.emplace_back(size, m);
  std::ostringstream settings;
  settings << o.fineTune.toJson().dump() << "\nsizes";
  for (size_t size : sizes) settings << " " << size;
  settings << "\nmethods";
  for (const auto& m : o.methods) settings << " " << m;
  settings << "\nruns " << runs << "\nseed " << o.seed << "\n";
  spreadOverRanks("experiment exploration", settings.str(), jobs.size(), [&](size_t k) {
    const auto& [size, m] = jobs[k];
    const std::string run = joinPath(runs, m + "_" + std::to_string(size));
    if (finishedRun(run)) return;
    const tasks::TaskSet tasks = firstTasks(m == "pre" ? preAll : hgeAll, size);
    fs::create_directories(run);
    tasks.save(joinPath(run, "tasks.json"));  // what this run is trained on
    TrainConfig cfg = o.fineTune;
    cfg.policy = Policy::Base;
    cfg.reinforce = m != "hge_il";  // hge, pre: imitation + A2C; hge_il: imitation only
    if (m == "hge_il") cfg.mlWeight = 1;
    if (cfg.mlWeight <= 0) cfg.mlWeight = 0.2;
    cfg.seed = o.seed;
    TrainData data;
    data.world = in.world;
    data.trainTasks = &tasks;
    data.train = agent::prepareEpisodes(tasks, graphs, vocab, cfg.model.maxInstructionLength);
    const bool resume = fs::exists(joinPath(run, "checkpoint.pt"));  // killed before the end
    trainAgent(cfg, data, run, resume, resume ? "" : in.baseFile, progress);
  }, progress);
  if (ranks().rank != 0) return result;
  {
    auto base = agent::loadAgent(in.baseFile);
    json r = evaluateOnTb(base.model, in.world, tbEpisodes, tb, o.seed);
    r["method"] = "base";
    r["size"] = 0;
    rows.push_back(r);
    if (progress) std::printf("base on T_b: SR %.3f\n", r["sr"].get<double>());
  }
  for (size_t size : sizes) {
    for (const auto& m : o.methods) {
      const std::string run = joinPath(runs, m + "_" + std::to_string(size));
      auto tuned = agent::loadAgent(joinPath(run, "last.pt"));
      json r = evaluateOnTb(tuned.model, in.world, tbEpisodes, tb, o.seed);
      r["method"] = m;
      r["size"] = size;
      rows.push_back(r);
      if (progress) std::printf("%s %zu on T_b: SR %.3f\n", m.c_str(), size, r["sr"].get<double>());
    }
  }
  result["rows"] = rows;
  return result;
}

}  // namespace justask::train
