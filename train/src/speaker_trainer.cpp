#include "justask/train/speaker_trainer.h"

#include <sstream>
#include <algorithm>
#include <filesystem>
#include <optional>
#include <fstream>
#include <numeric>
#include <random>

#include "justask/agent/angle_features.h"
#include "justask/agent/compute_threads.h"
#include "justask/agent/model_io.h"
#include "justask/core/append_log.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/core/progress.h"
#include "justask/core/ranks.h"
#include "justask/core/timer.h"
#include "justask/tasks/bleu.h"
#include "data_parallel.h"
#include "run_state.h"

namespace justask::train {

SpeakerInputs speakerInputs(const AgentWorld& world, const std::vector<const SpeakerPath*>& paths) {
  const int D = world.features.dim(), F = D + agent::kAngleFeatureSize;
  const int64_t B = int64_t(paths.size());
  int64_t T = 1;
  for (const auto* p : paths) T = std::max<int64_t>(T, int64_t(p->path.size()));
  SpeakerInputs in;
  in.views = torch::zeros({B, T, 36, F});
  in.actions = torch::zeros({B, T, F});
  in.lengths = torch::empty({B}, torch::kInt64);
  float* views = in.views.data_ptr<float>();
  float* actions = in.actions.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    const SpeakerPath& p = *paths[size_t(b)];
    if (p.path.empty()) throw InvalidArgument("speaker: path " + p.id + " is empty");
    in.lengths[b] = int64_t(p.path.size());
    int heading = nearestHeadingIndex(p.heading);
    for (size_t t = 0; t < p.path.size(); ++t) {
      fillViewFeatures(world, p.scan, p.path[t], heading, views + (b * T + int64_t(t)) * 36 * F);
      if (t + 1 == p.path.size()) break;  // STOP: zeros
      const auto& cl = world.candidates->get(p.scan, p.path[t], heading);
      auto c = std::find_if(cl.begin(), cl.end(), [&](const auto& v) { return v.viewpoint->index == p.path[t + 1]; });
      if (c == cl.end()) {
        const auto& g = world.graphs->at(p.scan);
        throw InvalidArgument("speaker: path " + p.id + ": " + g.viewpoint(p.path[t + 1]).id +
                              " is not a navigable candidate of " + g.viewpoint(p.path[t]).id);
      }
      fillCandidateFeature(world, p.scan, p.path[t], *c, actions + (b * T + int64_t(t)) * F);
      heading = c->viewIndex % navgraph::kHeadingCount;
    }
  }
  return in;
}

namespace {

std::vector<SpeakerPath> taskPaths(const AgentWorld& world, const tasks::TaskSet& tasks) {
  std::vector<SpeakerPath> out;
  for (const auto& t : tasks.tasks()) {
    const int scan = world.graphs->index(t.scan);
    const auto& g = world.graphs->at(scan);
    SpeakerPath p{scan, {}, t.heading, t.pathId};
    for (const auto& v : t.path) p.path.push_back(g.index(v));
    out.push_back(std::move(p));
  }
  return out;
}

std::string wordsToText(const std::vector<int64_t>& ids, const tasks::Vocab& vocab) {
  std::string s;
  for (int64_t id : ids) {
    if (!s.empty()) s += ' ';
    s += vocab.word(int(id));
  }
  return s;
}

}  // namespace

std::vector<std::string> describePaths(agent::Speaker& speaker, const AgentWorld& world, const tasks::TaskSet& tasks,
                                       const tasks::Vocab& vocab) {
  torch::NoGradGuard noGrad;
  const bool wasTraining = speaker->is_training();
  speaker->eval();
  const auto paths = taskPaths(world, tasks);
  std::vector<std::string> out;
  for (size_t i = 0; i < paths.size(); i += 64) {
    std::vector<const SpeakerPath*> batch;
    for (size_t j = i; j < std::min(paths.size(), i + 64); ++j) batch.push_back(&paths[j]);
    const auto in = speakerInputs(world, batch);
    auto [ctx, mask] = speaker->encode(in.views, in.actions, in.lengths);
    for (const auto& w : speaker->generate(ctx, mask, vocab.bosIndex(), vocab.eosIndex())) out.push_back(wordsToText(w, vocab));
  }
  speaker->train(wasTraining);
  return out;
}

tasks::TaskSet describedTasks(agent::Speaker& speaker, const AgentWorld& world, const tasks::TaskSet& tasks,
                                 const tasks::Vocab& vocab) {
  const auto words = describePaths(speaker, world, tasks, vocab);
  tasks::TaskSet out;
  for (size_t i = 0; i < words.size(); ++i) {
    auto t = tasks.tasks()[i];
    t.instructions = {words[i]};
    out.add(std::move(t));
  }
  return out;
}

double speakerBleu(agent::Speaker& speaker, const AgentWorld& world, const tasks::TaskSet& tasks,
                   const tasks::Vocab& vocab) {
  const auto generated = describePaths(speaker, world, tasks, vocab);
  std::vector<tasks::Sentence> hyps;
  std::vector<std::vector<tasks::Sentence>> refs;
  for (size_t i = 0; i < generated.size(); ++i) {
    hyps.push_back(tasks::bleuTokens(generated[i]));
    refs.emplace_back();
    for (const auto& r : tasks.tasks()[i].instructions) refs.back().push_back(tasks::bleuTokens(r));
  }
  return tasks::corpusBleu(hyps, refs);
}

SpeakerTrainSummary trainSpeaker(const SpeakerTrainOptions& oIn, const AgentWorld& world,
                                 const std::vector<agent::EnvEpisode>& train, const tasks::TaskSet* valTasks,
                                 const tasks::Vocab& vocab, const std::string& outDir, bool progress, bool resume) {
  if (train.empty()) throw InvalidArgument("speaker training: no training episodes");
  if (oIn.iterations < 1 || oIn.batchSize < 1) throw InvalidArgument("speaker training: iterations and batch must be >= 1");
  namespace fs = std::filesystem;
  // mpirun (docs/SCALING.md): each rank trains on its slice of every batch, the gradients
  // summed over the ranks; rank 0 alone validates and writes the run folder.
  const RankInfo& rk = ranks();
  const bool writer = rk.rank == 0;
  fs::create_directories(outDir);
  if (writer) removeStaleTemporaries(outDir);  // a killed run's
  const std::string ckptPath = joinPath(outDir, "checkpoint.pt");
  const std::string csvPath = joinPath(outDir, "log.csv");
  SpeakerTrainOptions o = oIn;
  SpeakerTrainSummary s;
  double elapsedBefore = 0;
  int startIter = 0;
  if (resume) {
    const nlohmann::json st = readCheckpointState(ckptPath, "speaker");
    try {
      o.model = agent::SpeakerConfig::fromJson(st.at("model"));
      o.batchSize = st.at("batch_size").get<int>();
      o.learningRate = st.at("learning_rate").get<double>();
      o.gradClip = st.at("grad_clip").get<double>();
      o.evalEvery = st.at("eval_every").get<int>();
      o.seed = st.at("seed").get<uint64_t>();
      startIter = st.at("iteration").get<int>();
      s.bestBleu = st.at("best_bleu").get<double>();
      s.bestIteration = st.at("best_iteration").get<int>();
      elapsedBefore = st.at("seconds").get<double>();
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(ckptPath, "state", std::string("bad speaker checkpoint state (") + e.what() + ")");
    }
  }
  requireBatchSplits("speaker training", o.batchSize);
  requireSameSettings("speaker train", o.model.toJson().dump() + "\nbatch " + std::to_string(o.batchSize) + " lr " +
                                           std::to_string(o.learningRate) + " seed " + std::to_string(o.seed) +
                                           " iterations " + std::to_string(o.iterations) + "\nout " + outDir +
                                           "\ntrain " + std::to_string(train.size()) + "\n");
  torch::manual_seed(o.seed);
  agent::setComputeThreads(o.threads);
  agent::SpeakerConfig mc = o.model;
  mc.vocabSize = vocab.size();
  mc.featureSize = world.features.dim();
  agent::Speaker speaker(mc);
  torch::optim::Adam optim(speaker->parameters(), torch::optim::AdamOptions(o.learningRate));
  if (resume) {
    restoreCheckpoint(ckptPath, "speaker", *speaker, optim);
    if (writer) truncateLog(csvPath, startIter, true);
  } else if (writer) {
    writeFileAtomic(csvPath, "iteration,loss,seconds,val_bleu\n");
  }
  broadcastModule(*speaker);
  if (rk.rank > 0) torch::manual_seed(o.seed + uint64_t(rk.rank));  // other dropout masks than rank 0's rows
  speaker->train();
  std::vector<SpeakerPath> paths;
  for (const auto& e : train) paths.push_back({e.scan, e.path, e.heading, e.instrId});

  const nlohmann::json meta = {{"iterations", o.iterations}, {"batch_size", o.batchSize},
                               {"learning_rate", o.learningRate}, {"seed", o.seed}};
  auto saveCheckpoint = [&](int iteration, double seconds) {
    if (!writer) return;
    writeCheckpoint(ckptPath, "speaker", *speaker, optim,
                    {{"model", o.model.toJson()}, {"batch_size", o.batchSize}, {"learning_rate", o.learningRate},
                     {"grad_clip", o.gradClip}, {"eval_every", o.evalEvery}, {"seed", o.seed}, {"iteration", iteration},
                     {"best_bleu", s.bestBleu}, {"best_iteration", s.bestIteration}, {"seconds", seconds}});
  };
  std::optional<AppendLog> csv;
  if (writer) csv.emplace(csvPath);
  Stopwatch clock;
  ProgressBar bar("train speaker" + (rk.size > 1 ? " (" + std::to_string(rk.size) + " ranks)" : std::string()),
                  size_t(o.iterations), progress && writer);
  bar.resumeAt(size_t(startIter));
  std::vector<size_t> perm;
  int64_t permEpoch = -1;
  int it = startIter;
  s.iterations = startIter;
  while (it < o.iterations) {
    // Rank 0's clock decides for every rank.
    if (o.maxMinutes > 0 && rankZeroSays(clock.seconds() > 60 * o.maxMinutes)) break;
    const auto eps = rankRows(batchOf(train, o.seed, it, o.batchSize, perm, permEpoch));
    ++it;
    std::vector<const SpeakerPath*> batch;
    for (const auto* e : eps) batch.push_back(&paths[size_t(e - train.data())]);
    int L = 2;
    for (const auto* e : eps) L = std::max(L, e->length);
    auto tokens = torch::empty({int64_t(eps.size()), L}, torch::kInt64);
    for (size_t b = 0; b < eps.size(); ++b) {
      tokens[int64_t(b)] = torch::tensor(std::vector<int64_t>(eps[b]->tokens.begin(), eps[b]->tokens.begin() + L));
    }
    const auto in = speakerInputs(world, batch);
    auto [ctx, mask] = speaker->encode(in.views, in.actions, in.lengths);
    auto logits = speaker->decode(tokens.narrow(1, 0, L - 1), ctx, mask);
    const torch::Tensor targets = tokens.narrow(1, 1, L - 1).reshape({-1});
    torch::Tensor loss;
    double lossValue = 0;
    if (rk.size == 1) {
      loss = torch::nn::functional::cross_entropy(
          logits.reshape({-1, mc.vocabSize}), targets,
          torch::nn::functional::CrossEntropyFuncOptions().ignore_index(vocab.padIndex()));
    } else {
      // The whole batch's mean over its words: each rank's summed loss over the words of all
      // ranks, the gradients then summed (reduceGradients with scale 1).
      double words = double(targets.ne(vocab.padIndex()).sum().item<int64_t>());
      allReduceSum(&words, 1);
      loss = torch::nn::functional::cross_entropy(
                 logits.reshape({-1, mc.vocabSize}), targets,
                 torch::nn::functional::CrossEntropyFuncOptions().ignore_index(vocab.padIndex()).reduction(torch::kSum)) /
             std::max(1.0, words);
    }
    optim.zero_grad();
    loss.backward();
    reduceGradients(optim, 1.0);
    torch::nn::utils::clip_grad_norm_(speaker->parameters(), o.gradClip);
    optim.step();
    lossValue = loss.item<double>();
    allReduceSum(&lossValue, 1);
    s.iterations = it;
    std::string bleuCell;
    const bool last = it == o.iterations || (o.maxMinutes > 0 && clock.seconds() > 60 * o.maxMinutes);
    const bool evalNow = it % o.evalEvery == 0 || last;
    if (valTasks && evalNow && writer) {
      const double bleu = speakerBleu(speaker, world, *valTasks, vocab);
      bleuCell = std::to_string(bleu);
      if (bleu > s.bestBleu) {
        s.bestBleu = bleu;
        s.bestIteration = it;
        auto m = meta;
        m["iteration"] = it;
        m["val_bleu"] = bleu;
        agent::saveSpeaker(joinPath(outDir, "best.pt"), speaker, m);
      }
    }
    std::ostringstream row;
    row << it << "," << lossValue << "," << elapsedBefore + clock.seconds() << "," << bleuCell;
    if (writer) csv->appendLine(row.str());
    if (evalNow) saveCheckpoint(it, elapsedBefore + clock.seconds());
    bar.update(size_t(it));
  }
  bar.finish();
  saveCheckpoint(it, elapsedBefore + clock.seconds());
  s.seconds = elapsedBefore + clock.seconds();
  if (!writer) return s;
  auto m = meta;
  m["iteration"] = s.iterations;
  agent::saveSpeaker(joinPath(outDir, "last.pt"), speaker, m);
  if (!valTasks) agent::saveSpeaker(joinPath(outDir, "best.pt"), speaker, m);
  s.seconds = elapsedBefore + clock.seconds();
  return s;
}

}  // namespace justask::train
