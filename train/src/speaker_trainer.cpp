#include "justask/train/speaker_trainer.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

#include "justask/agent/angle_features.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/progress.h"
#include "justask/core/timer.h"
#include "justask/navgraph/bleu.h"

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

std::vector<SpeakerPath> taskPaths(const AgentWorld& world, const navgraph::TaskSet& tasks) {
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

std::string wordsToText(const std::vector<int64_t>& ids, const navgraph::Vocab& vocab) {
  std::string s;
  for (int64_t id : ids) {
    if (!s.empty()) s += ' ';
    s += vocab.word(int(id));
  }
  return s;
}

}  // namespace

std::vector<std::string> describePaths(agent::Speaker& speaker, const AgentWorld& world, const navgraph::TaskSet& tasks,
                                       const navgraph::Vocab& vocab) {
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

double speakerBleu(agent::Speaker& speaker, const AgentWorld& world, const navgraph::TaskSet& tasks,
                   const navgraph::Vocab& vocab) {
  const auto generated = describePaths(speaker, world, tasks, vocab);
  std::vector<navgraph::Sentence> hyps;
  std::vector<std::vector<navgraph::Sentence>> refs;
  for (size_t i = 0; i < generated.size(); ++i) {
    hyps.push_back(navgraph::bleuTokens(generated[i]));
    refs.emplace_back();
    for (const auto& r : tasks.tasks()[i].instructions) refs.back().push_back(navgraph::bleuTokens(r));
  }
  return navgraph::corpusBleu(hyps, refs);
}

SpeakerTrainSummary trainSpeaker(const SpeakerTrainOptions& o, const AgentWorld& world,
                                 const std::vector<agent::EnvEpisode>& train, const navgraph::TaskSet* valTasks,
                                 const navgraph::Vocab& vocab, const std::string& outDir, bool progress) {
  if (train.empty()) throw InvalidArgument("speaker training: no training episodes");
  if (o.iterations < 1 || o.batchSize < 1) throw InvalidArgument("speaker training: iterations and batch must be >= 1");
  std::filesystem::create_directories(outDir);
  torch::manual_seed(o.seed);
  if (o.threads > 0) torch::set_num_threads(o.threads);
  agent::SpeakerConfig mc = o.model;
  mc.vocabSize = vocab.size();
  mc.featureSize = world.features.dim();
  agent::Speaker speaker(mc);
  speaker->train();
  torch::optim::Adam optim(speaker->parameters(), torch::optim::AdamOptions(o.learningRate));
  std::vector<SpeakerPath> paths;
  for (const auto& e : train) paths.push_back({e.scan, e.path, e.heading, e.instrId});
  std::vector<size_t> order(train.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::mt19937_64 rng(o.seed);
  std::shuffle(order.begin(), order.end(), rng);

  const nlohmann::json meta = {{"iterations", o.iterations}, {"batch_size", o.batchSize},
                               {"learning_rate", o.learningRate}, {"seed", o.seed}};
  std::ofstream csv(outDir + "/log.csv");
  csv << "iteration,loss,seconds,val_bleu\n";
  SpeakerTrainSummary s;
  Stopwatch clock;
  ProgressBar bar("train speaker", size_t(o.iterations), progress);
  size_t next = 0;
  for (int it = 1; it <= o.iterations; ++it) {
    std::vector<const SpeakerPath*> batch;
    std::vector<const agent::EnvEpisode*> eps;
    for (int b = 0; b < o.batchSize; ++b) {
      if (next == order.size()) {
        std::shuffle(order.begin(), order.end(), rng);
        next = 0;
      }
      batch.push_back(&paths[order[next]]);
      eps.push_back(&train[order[next++]]);
    }
    int L = 2;
    for (const auto* e : eps) L = std::max(L, e->length);
    auto tokens = torch::empty({int64_t(eps.size()), L}, torch::kInt64);
    for (size_t b = 0; b < eps.size(); ++b) {
      tokens[int64_t(b)] = torch::tensor(std::vector<int64_t>(eps[b]->tokens.begin(), eps[b]->tokens.begin() + L));
    }
    const auto in = speakerInputs(world, batch);
    auto [ctx, mask] = speaker->encode(in.views, in.actions, in.lengths);
    auto logits = speaker->decode(tokens.narrow(1, 0, L - 1), ctx, mask);
    auto loss = torch::nn::functional::cross_entropy(
        logits.reshape({-1, mc.vocabSize}), tokens.narrow(1, 1, L - 1).reshape({-1}),
        torch::nn::functional::CrossEntropyFuncOptions().ignore_index(vocab.padIndex()));
    optim.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(speaker->parameters(), o.gradClip);
    optim.step();
    s.iterations = it;
    std::string bleuCell;
    const bool stop = o.maxMinutes > 0 && clock.seconds() > 60 * o.maxMinutes;
    if (valTasks && (it % o.evalEvery == 0 || it == o.iterations || stop)) {
      const double bleu = speakerBleu(speaker, world, *valTasks, vocab);
      bleuCell = std::to_string(bleu);
      if (bleu > s.bestBleu) {
        s.bestBleu = bleu;
        s.bestIteration = it;
        auto m = meta;
        m["iteration"] = it;
        m["val_bleu"] = bleu;
        agent::saveSpeaker(outDir + "/best.pt", speaker, m);
      }
    }
    csv << it << "," << loss.item<double>() << "," << clock.seconds() << "," << bleuCell << "\n";
    csv.flush();
    bar.update(size_t(it));
    if (stop) break;
  }
  bar.finish();
  auto m = meta;
  m["iteration"] = s.iterations;
  agent::saveSpeaker(outDir + "/last.pt", speaker, m);
  if (!valTasks) agent::saveSpeaker(outDir + "/best.pt", speaker, m);
  s.seconds = clock.seconds();
  return s;
}

}  // namespace justask::train
