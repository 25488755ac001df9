#include "justask/train/runs.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "justask/core/ranks.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/core/string_util.h"
#include "justask/core/timer.h"
#include "justask/train/exploration_experiment.h"

namespace justask::train {

namespace fs = std::filesystem;
using nlohmann::json;

WorldTasks loadWorldTasks(const World& w, const std::string& file, int maxInstructionLength, bool requireFeatures) {
  WorldTasks t{tasks::TaskSet::load(file, w.world.graphs.get()), {}};
  t.episodes = agent::prepareEpisodes(t.tasks, *w.world.graphs, w.vocab, maxInstructionLength);
  if (requireFeatures) w.world.features.requireScans(t.episodes);
  return t;
}

namespace {

// What an agent file says it was trained as ("base" when it does not say).
std::string trainedPolicy(const agent::LoadedAgent& a) { return a.meta.value("policy", std::string("base")); }

}  // namespace

agent::LoadedAgent loadCheckedAgent(const std::string& file, const World& w, const std::string& policy) {
  auto a = agent::loadAgent(file);
  checkAgentMatches(a, w, file);
  const std::string p = trainedPolicy(a);
  if (!policy.empty() && p != policy) {
    throw InvalidArgument(file + ": expected an agent trained as " + policy + ", this one is " + p);
  }
  a.model->eval();
  return a;
}

TrainConfig startConfig(const std::string& configFile, const std::string& out, bool resume) {
  TrainConfig config;
  if (!configFile.empty()) config = TrainConfig::loadFile(configFile);
  const std::string stored = joinPath(out, "config.json");
  if (resume && fs::exists(stored)) {
    config.iterations = TrainConfig::loadFile(stored).iterations;
  }
  return config;
}

TrainSummary runAgentTraining(const World& w, TrainConfig config, const AgentTrainRun& run) {
  config.model.vocabSize = w.vocab.size();
  config.model.featureSize = w.world.imageDim();
  TrainData data;
  data.world = w.world;
  // Both task files are loaded before either is checked for features (as the errors expect).
  WorldTasks train = loadWorldTasks(w, run.train, config.model.maxInstructionLength, false);
  std::unique_ptr<WorldTasks> val;
  if (!run.val.empty()) {
    val = std::make_unique<WorldTasks>(loadWorldTasks(w, run.val, config.model.maxInstructionLength, false));
  }
  data.trainTasks = &train.tasks;
  data.valTasks = val ? &val->tasks : nullptr;
  data.train = std::move(train.episodes);
  if (val) data.val = std::move(val->episodes);
  data.world.features.requireScans(data.train);
  data.world.features.requireScans(data.val);
  const WorldOptions& o = w.options;
  const bool speaks = ranks().rank == 0;  // mpirun: rank 0 speaks for the job
  if (speaks)
    std::printf("training %s agent: %zu episodes, features %s (D=%d), %d iterations of batch %d%s -> %s\n",
                policyName(config.policy).c_str(), data.train.size(),
                !o.pixels.empty() ? (config.fineTuneCnn ? "end to end, CNN fine-tuned" : "end to end, CNN frozen")
                : o.features.empty() ? "blind" : o.features.c_str(),
                config.model.featureSize, config.iterations, config.batchSize,
                ranks().size > 1 ? (" over " + std::to_string(ranks().size) + " ranks").c_str() : "", run.out.c_str());
  const auto s = trainAgent(config, data, run.out, run.resume, run.init, run.progress);
  if (speaks)
    std::printf("trained %d iterations in %.1f s; best val SR %.3f at iteration %d; agent: %s\n", s.iterations,
                s.seconds, s.bestSuccess, s.bestIteration, joinPath(run.out, "best.pt").c_str());
  return s;
}

AgentEvalResult runAgentEval(const World& w, const AgentEvalRun& run) {
  auto loaded = agent::loadAgent(run.agent);
  checkAgentMatches(loaded, w, run.agent);
  const std::string trainedAs = trainedPolicy(loaded);
  EvalOptions o = run.options;
  o.policy = parsePolicy(run.policy.empty() ? trainedAs : run.policy);
  if (o.policy == Policy::ASA && trainedAs != "asa") {
    throw InvalidArgument("--policy asa needs an agent trained as ASA (" + run.agent + " is " + trainedAs + ")");
  }
  const WorldTasks t = loadWorldTasks(w, run.tasks, loaded.model->config().maxInstructionLength);
  Stopwatch clock;
  AgentEvalResult r;
  r.policy = o.policy;
  r.result = evaluateAgent(loaded.model, w.world, t.episodes, t.tasks, o);
  r.seconds = clock.seconds();
  if (!run.out.empty()) tasks::writeTrajectories(run.out, r.result.trajectories);
  if (!run.json.empty()) writeFileAtomic(run.json, tasks::scoresToJson(r.result.summary, r.result.scores));
  if (!run.log.empty()) tasks::writeInteractionLog(run.log, interactionLog(r.result, t.tasks, policyName(o.policy)));
  return r;
}

SpeakerTrainSummary runSpeakerTraining(const World& w, const SpeakerTrainOptions& options, const std::string& train,
                                       const std::string& val, const std::string& out, bool progress, bool resume) {
  const auto t = loadWorldTasks(w, train, options.model.maxLength, false);
  std::unique_ptr<tasks::TaskSet> valTasks;
  if (!val.empty()) valTasks = std::make_unique<tasks::TaskSet>(tasks::TaskSet::load(val, w.world.graphs.get()));
  w.world.features.requireScans(t.episodes);
  return trainSpeaker(options, w.world, t.episodes, valTasks.get(), w.vocab, out, progress, resume);
}

void writeExperimentResults(json j, const std::string& out, const std::string& split, const std::string& agents,
                            const std::string& command) {
  j["split"] = split;
  j["agent"] = agents;
  j["command"] = command;
  const auto parent = fs::path(out).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  writeFileAtomic(out, j.dump(2) + "\n");
}

ExperimentResult runMcExperiment(const World& w, const std::string& tasks, const std::string& agent,
                                 const std::string& epsilons, uint64_t seed) {
  auto a = loadCheckedAgent(agent, w, "base");
  const WorldTasks t = loadWorldTasks(w, tasks);
  return {mcSweep(a.model, w.world, t.episodes, t.tasks, parseNumberList(epsilons, "--epsilons"), seed), agent};
}

ExperimentResult runAsaExperiment(const World& w, const std::string& tasks, const AsaExperimentRun& run,
                                  uint64_t seed) {
  std::vector<std::string> files = run.agents;
  if (!run.askRewards.empty()) {
    if (run.base.empty() || run.trainTasks.empty() || run.runs.empty()) {
      throw InvalidArgument("--ask-rewards needs --base, --train-tasks and --runs");
    }
    const auto tt = tasks::TaskSet::load(run.trainTasks, w.world.graphs.get());
    loadCheckedAgent(run.base, w, "base");
    const auto rewards = parseNumberList(run.askRewards, "--ask-rewards");
    auto dirOf = [&](double r) { return joinPath(run.runs, "asa_" + std::to_string(r).substr(0, 4)); };
    // mpirun: one run per rank at a time (docs/SCALING.md), rank 0 evaluates them all.
    const std::string settings = "ask rewards " + run.askRewards + "\nbase " + run.base + "\ntrain tasks " +
                                 run.trainTasks + "\nruns " + run.runs + "\niterations " +
                                 std::to_string(run.iterations) + " minutes " + std::to_string(run.minutes) + "\n";
    spreadOverRanks("experiment asa", settings, rewards.size(), [&](size_t k) {
      const double r = rewards[k];
      trainExperimentAsa(w.world, w.vocab, tt, run.base, dirOf(r), run.iterations, run.minutes,
                         [r](TrainConfig& cfg) { cfg.askReward = r; });
    });
    for (double r : rewards) files.push_back(joinPath(dirOf(r), "last.pt"));
    if (ranks().rank != 0) return {};
  }
  if (files.empty()) throw InvalidArgument("give ASA agents with --agent, or --ask-rewards to train them");
  const WorldTasks t = loadWorldTasks(w, tasks);
  std::vector<std::pair<double, agent::EnvDropModel>> list;
  for (const auto& f : files) {
    auto a = loadCheckedAgent(f, w, "asa");
    list.emplace_back(a.meta["train_config"].value("ask_reward", 0.1), a.model);
  }
  return {asaSweep(list, w.world, t.episodes, t.tasks, seed), joinList(files, ",")};
}

ExperimentResult runNoiseExperiment(const World& w, const std::string& tasks, const NoiseExperimentRun& run,
                                    uint64_t seed) {
  auto b = loadCheckedAgent(run.base, w, "base");
  auto load = [&](const std::string& f) { return NoiseSweepAsa::of(loadCheckedAgent(f, w, "asa")); };
  auto a = load(run.asa);
  const auto noiseList = parseNumberList(run.noises, "--noises");
  std::vector<NoiseSweepAsa> underNoise;
  std::string names = run.base + "," + run.asa;
  auto addUnderNoise = [&](const std::string& f) {
    underNoise.push_back(load(f));
    if (underNoise.back().trainedNoise <= 0) {
      throw InvalidArgument(f + ": trained with exact answers (train_config noise 0); give it as --asa");
    }
    names += "," + f;
  };
  for (const auto& f : run.underNoise) addUnderNoise(f);
  if (!run.trainNoises.empty()) {
    if (run.trainTasks.empty() || run.runs.empty()) throw InvalidArgument("--train-noises needs --train-tasks and --runs");
    const auto cs = parseNumberList(run.trainNoises, "--train-noises");
    for (double c : cs) {
      if (c <= 0 || c > 1) throw InvalidArgument("--train-noises: " + std::to_string(c) + " is not in (0, 1]");
    }
    const auto tt = tasks::TaskSet::load(run.trainTasks, w.world.graphs.get());
    auto dirOf = [&](double c) { return joinPath(run.runs, "asa_noise_" + std::to_string(c).substr(0, 4)); };
    // mpirun: one run per rank at a time (docs/SCALING.md), rank 0 evaluates them all.
    const std::string settings = "train noises " + run.trainNoises + "\nbase " + run.base + "\nasa " + run.asa +
                                 "\ntrain tasks " + run.trainTasks + "\nruns " + run.runs + "\niterations " +
                                 std::to_string(run.iterations) + " minutes " + std::to_string(run.minutes) + "\n";
    spreadOverRanks("experiment noise", settings, cs.size(), [&](size_t k) {
      const double c = cs[k];
      trainExperimentAsa(w.world, w.vocab, tt, run.base, dirOf(c), run.iterations, run.minutes,
                         [&](TrainConfig& cfg) {
                           cfg.askReward = a.askReward;
                           cfg.noise = c;
                         });
    });
    if (ranks().rank != 0) return {};
    for (double c : cs) addUnderNoise(joinPath(dirOf(c), "last.pt"));
  }
  const WorldTasks t = loadWorldTasks(w, tasks);
  return {noiseSweep(b.model, run.epsilon, a, underNoise, w.world, t.episodes, t.tasks, noiseList, seed), names};
}

ExperimentResult runExplorationExperiment(const World& w, const std::string& tasks,
                                          const ExplorationExperimentRun& run, uint64_t seed) {
  ExplorationOptions eo;
  eo.split = tasks::parseSplitKind(run.kind);
  eo.sizes.clear();
  for (double s : parseNumberList(run.sizes, "--sizes")) {
    if (s < 1 || s != double(size_t(s))) throw InvalidArgument("--sizes: expected whole numbers >= 1, got " + run.sizes);
    eo.sizes.push_back(size_t(s));
  }
  eo.methods = parseExplorationMethods(run.methods);
  eo.exploreNoise = run.exploreNoise;
  eo.interactionLog = run.log;
  eo.seed = seed;
  auto b = loadCheckedAgent(run.base, w, "base");
  eo.fineTune = TrainConfig::fromJson(b.meta.value("train_config", json::object()));
  eo.fineTune.iterations = run.iterations;
  eo.fineTune.learningRate = run.learningRate;
  eo.fineTune.maxMinutes = run.minutes;
  eo.fineTune.threads = run.threads;
  eo.fineTune.evalEvery = std::max(1, run.iterations / 4);
  setUpTrainingProcess(eo.fineTune);
  ExplorationInputs in;
  in.world = w.world;
  in.vocab = &w.vocab;
  in.baseFile = run.base;
  in.asa = loadCheckedAgent(run.asa, w, "asa").model;
  if (std::find(eo.methods.begin(), eo.methods.end(), "pre") != eo.methods.end()) {
    if (run.speaker.empty()) throw InvalidArgument("--methods with pre needs --speaker");
    in.speaker = loadMatchingSpeaker(run.speaker, w).speaker;
  }
  const auto env = tasks::TaskSet::load(tasks, w.world.graphs.get());
  return {explorationExperiment(eo, in, env, run.runs, run.progress),
          run.base + "," + run.asa + (run.speaker.empty() ? "" : "," + run.speaker)};
}

}  // namespace justask::train
