#include "demo_agents.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "justask/agent/model_io.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/features/precompute.h"
#include "justask/renderer/image.h"
#include "justask/renderer/renderer.h"
#include "justask/renderer/snapshot.h"
#include "justask/scene/mesh_io.h"
#include "justask/tasks/tokenizer.h"
#include "justask/train/experiments.h"
#include "justask/train/question_snapshots.h"
#include "justask/train/report.h"
#include "justask/train/trainer.h"

namespace justask::train {

namespace fs = std::filesystem;
using nlohmann::json;

std::string shippedAgentsDir() {
  // The agents sit beside the default CNN: assets/models/default_cnn.onnx -> assets/agents.
  return (fs::path(features::defaultCnnPath()).parent_path().parent_path() / "agents").string();
}

void runDemoAgents(const DemoAgentOptions& o) {
  const std::string agentsDir = o.retrain ? joinPath(o.out, "agents") : shippedAgentsDir();
  const std::string vocabFile = joinPath(agentsDir, "procedural_vocab.txt");
  const std::string baseFile = joinPath(agentsDir, "procedural_base.pt");
  const std::string asaFile = joinPath(agentsDir, "procedural_asa.pt");
  // The ASA trained under answer noise C = 0.4 (the noise sweep's agent at that C).
  const std::string noisyAsaFile = joinPath(agentsDir, "procedural_asa_noise04.pt");
  const std::string conn = joinPath(o.dataset, "connectivity");

  AgentWorld world;
  world.graphs = std::make_shared<const navgraph::NavGraphSet>(navgraph::NavGraphSet::load(conn));
  world.candidates = std::make_shared<const navgraph::CandidateIndex>(world.graphs);
  const tasks::TaskSet trainTasks = tasks::TaskSet::load(joinPath(o.dataset, "tasks/R2R_train.json"), world.graphs.get());
  const tasks::TaskSet unseen = tasks::TaskSet::load(joinPath(o.dataset, "tasks/R2R_val_unseen.json"), world.graphs.get());

  if (o.retrain) {
    std::cout << "== 6a. training the default agents (--retrain) -> " << agentsDir << "\n";
    fs::create_directories(agentsDir);
    // The same vocabulary as the shipped agents' (rebuilt from the training split when absent).
    const std::string shippedVocab = joinPath(shippedAgentsDir(), "procedural_vocab.txt");
    if (!fs::exists(vocabFile)) {
      if (fs::exists(shippedVocab)) fs::copy_file(shippedVocab, vocabFile);
      else tasks::buildVocab(trainTasks.allInstructions(), 5).save(vocabFile);
    }
    const auto vocab = tasks::Vocab::load(vocabFile);
    features::PrecomputeOptions fo;
    fo.dataset = o.dataset;
    fo.out = joinPath(o.out, "features/default_cnn_all.h5");
    fo.width = fo.height = 224;
    fo.replaceStale = true;
    const auto fr = features::precomputeFeatures(fo);
    std::printf("   features of all houses: %zu viewpoints -> %s\n", fr.viewpoints, fo.out.c_str());
    const auto all = features::loadFeatureStore(fo.out);
    TrainData data;
    data.world = world;
    data.world.features = agent::ViewFeatureTable(all, *world.graphs);
    const tasks::TaskSet valSeen = tasks::TaskSet::load(joinPath(o.dataset, "tasks/R2R_val_seen.json"), world.graphs.get());
    data.trainTasks = &trainTasks;
    data.valTasks = &valSeen;
    data.train = agent::prepareEpisodes(trainTasks, *world.graphs, vocab);
    data.val = agent::prepareEpisodes(valSeen, *world.graphs, vocab);
    // The shipped agents' training config (assets/agents/procedural_config.json).
    const std::string configFile = joinPath(shippedAgentsDir(), "procedural_config.json");
    TrainConfig c = TrainConfig::loadFile(configFile);
    c.model.vocabSize = vocab.size();
    c.model.featureSize = all.dim();
    c.iterations = o.baseIterations;
    c.seed = o.seed;
    trainAgent(c, data, joinPath(o.out, "runs/base"), fs::exists(joinPath(o.out, "runs/base/checkpoint.pt")), "", true);
    fs::copy_file(joinPath(o.out, "runs/base/best.pt"), baseFile, fs::copy_options::overwrite_existing);
    TrainConfig a = c;
    a.policy = Policy::ASA;
    a.iterations = o.asaIterations;
    a.evalEvery = std::max(1, o.asaIterations / 4);  // the ASA's best is chosen among four validations
    const bool resumeAsa = fs::exists(joinPath(o.out, "runs/asa/checkpoint.pt"));
    trainAgent(a, data, joinPath(o.out, "runs/asa"), resumeAsa, resumeAsa ? "" : baseFile, true);
    fs::copy_file(joinPath(o.out, "runs/asa/best.pt"), asaFile, fs::copy_options::overwrite_existing);
    a.noise = 0.4;
    const bool resumeNoisy = fs::exists(joinPath(o.out, "runs/asa_noise04/checkpoint.pt"));
    trainAgent(a, data, joinPath(o.out, "runs/asa_noise04"), resumeNoisy, resumeNoisy ? "" : baseFile, true);
    fs::copy_file(joinPath(o.out, "runs/asa_noise04/best.pt"), noisyAsaFile, fs::copy_options::overwrite_existing);
  }
  for (const auto& f : {vocabFile, baseFile, asaFile, noisyAsaFile}) {
    if (!fs::exists(f)) throw IoError("default agent file missing: " + f + " (run `justask demo --retrain` to train them)");
  }
  const auto vocab = tasks::Vocab::load(vocabFile);
  const auto store = features::loadFeatureStore(o.unseenFeatures);
  world.features = agent::ViewFeatureTable(store, *world.graphs);
  auto base = agent::loadAgent(baseFile);
  auto asa = agent::loadAgent(asaFile);
  auto noisyAsa = agent::loadAgent(noisyAsaFile);
  for (auto* a : {&base, &asa, &noisyAsa}) {
    if (a->model->config().vocabSize != vocab.size() || a->model->config().featureSize != store.dim()) {
      throw InvalidArgument("default agents do not match this dataset's vocabulary / features (vocab " +
                            std::to_string(vocab.size()) + ", features " + std::to_string(store.dim()) +
                            "); run `justask demo --retrain`");
    }
  }
  const auto eps = agent::prepareEpisodes(unseen, *world.graphs, vocab);
  world.features.requireScans(eps);

  std::cout << "== 6. agents in the unseen houses (" << eps.size() << " episodes, simulated oracle): base, MC, ASA\n";
  const std::string results = joinPath(o.out, "results");
  fs::create_directories(results);
  auto mc = mcSweep(base.model, world, eps, unseen, parseNumberList(kMcEpsilons, "epsilons"), o.seed);
  auto asaAgent = NoiseSweepAsa::of(asa);
  std::vector<std::pair<double, agent::EnvDropModel>> asaList{{asaAgent.askReward, asa.model}};
  auto as = asaSweep(asaList, world, eps, unseen, o.seed);
  std::vector<NoiseSweepAsa> underNoise{NoiseSweepAsa::of(noisyAsa)};
  auto noise = noiseSweep(base.model, 0.5, asaAgent, underNoise, world, eps, unseen, {0.0, 0.2, 0.4}, o.seed);
  for (auto* j : {&mc, &as, &noise}) {
    (*j)["split"] = "val_unseen (procedural)";
    (*j)["agent"] = agentsDir;
  }
  writeFileAtomic(joinPath(results, "mc_sweep.json"), mc.dump(2) + "\n");
  writeFileAtomic(joinPath(results, "asa_sweep.json"), as.dump(2) + "\n");
  writeFileAtomic(joinPath(results, "noise_sweep.json"), noise.dump(2) + "\n");
  std::printf("   %-16s %6s %6s %6s %9s %6s\n", "policy", "SR", "SPL", "NE", "questions", "ask%");
  auto row = [](const json& r, const std::string& name) {
    std::printf("   %-16s %6.3f %6.3f %6.2f %9.2f %6.1f\n", name.c_str(), r["sr"].get<double>(), r["spl"].get<double>(),
                r["ne"].get<double>(), r["questions"].get<double>(), 100 * r["ask_percentage"].get<double>());
  };
  row(mc["rows"][0], "base");
  for (const auto& r : mc["rows"]) {  // MC at about 2 questions and at the paper's 0.5
    const double e = r.value("epsilon", -1.0);
    if (std::fabs(e - 0.04) < 1e-9) row(r, "MC eps=0.04");
    if (std::fabs(e - 0.5) < 1e-9) row(r, "MC eps=0.5");
  }
  row(as["rows"][0], "ASA");
  for (const auto& r : noise["rows"]) {  // answer noise 0.4: MC 0.5, the ASA, the ASA trained under it
    if (std::fabs(r["noise"].get<double>() - 0.4) > 1e-9) continue;
    row(r, r["policy"] == "mc" ? "MC 0.5, C=0.4" : r.value("under_noise", false) ? "ASA(C=0.4), C=0.4" : "ASA, C=0.4");
  }

  std::cout << "== 7. the snapshots a person sees when the agent asks\n";
  const std::string snapDir = joinPath(o.out, "snapshots");
  std::vector<tasks::InteractionRecord> log;
  for (auto [policy, model] : {std::pair<Policy, agent::EnvDropModel*>{Policy::MC, &base.model},
                               {Policy::ASA, &asa.model}}) {
    EvalOptions eo;
    eo.policy = policy;
    eo.seed = o.seed;
    std::vector<agent::EnvEpisode> first(eps.begin(), eps.begin() + std::min<size_t>(eps.size(), size_t(o.snapshotEpisodes)));
    const auto r = evaluateAgent(*model, world, first, unseen, eo);
    tasks::writeTrajectories(joinPath(o.out, "trajectories/" + policyName(policy) + "_agent.json"), r.trajectories);
    auto snaps = writeQuestionSnapshots(o.dataset, snapDir, policyName(policy), world, unseen, r);
    std::printf("   %s: %d snapshots (questions of the first %zu episodes) -> %s/%s/\n", policyName(policy).c_str(),
                snaps.written, r.trajectories.size(), snapDir.c_str(), policyName(policy).c_str());
    for (auto& rec : snaps.records) log.push_back(std::move(rec));
  }
  tasks::writeInteractionLog(joinPath(snapDir, "interactions.jsonl"), log);

  std::cout << "== 8. report\n";
  const std::string html = joinPath(o.out, "report.html");
  writeFileAtomic(html, renderReport(results, "justask demo: asking agents in unseen procedural houses"));
  std::cout << "   " << html << "\n";
}

}  // namespace justask::train
