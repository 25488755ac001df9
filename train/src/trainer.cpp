#include "justask/train/trainer.h"

#include "justask/agent/onnx_export.h"

#include "data_parallel.h"
#include "run_state.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "justask/agent/compute_threads.h"
#include "justask/agent/encoder_backward.h"
#include "justask/agent/model_io.h"
#include "justask/core/append_log.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/core/progress.h"
#include "justask/core/ranks.h"
#include "justask/core/timer.h"

namespace justask::train {

namespace fs = std::filesystem;
using nlohmann::json;

nlohmann::json TrainConfig::toJson() const {
  return {{"model", model.toJson()},
          {"policy", policyName(policy)},
          {"iterations", iterations},
          {"batch_size", batchSize},
          {"learning_rate", learningRate},
          {"ml_weight", mlWeight},
          {"reinforce", reinforce},
          {"gamma", gamma},
          {"entropy_weight", entropyWeight},
          {"grad_clip", gradClip},
          {"max_actions", maxActions},
          {"ask_reward", askReward},
          {"shaping", shaping},
          {"ask_imitation", askImitation},
          {"ask_imitation_gap", askImitationGap},
          {"max_questions", maxQuestions},
          {"noise", noise},
          {"fine_tune_cnn", fineTuneCnn},
          {"cnn_learning_rate", cnnLearningRate},
          {"eval_every", evalEvery},
          {"eval_episodes", evalEpisodes},
          {"seed", seed},
          {"threads", threads},
          {"max_minutes", maxMinutes}};
}

TrainConfig TrainConfig::fromJson(const nlohmann::json& j, TrainConfig c) {
  if (!j.is_object()) throw InvalidArgument("train config: expected a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const auto& v = it.value();
    auto bad = [&](const std::string& want) {
      return InvalidArgument("train config key '" + k + "': expected " + want + ", got " + v.dump());
    };
    // Integers are range-checked as 64-bit before narrowing (2^32 must not run as 0).
    auto integer = [&](int& dst, int lo, int64_t hi = std::numeric_limits<int>::max()) {
      if (!isIntegerIn(v, lo, hi)) {
        throw bad(hi == std::numeric_limits<int>::max() ? "an integer >= " + std::to_string(lo)
                                                        : "an integer in [" + std::to_string(lo) + ", " +
                                                              std::to_string(hi) + "]");
      }
      dst = v.get<int>();
    };
    auto number = [&](double& dst, double lo, double hi) {
      if (!v.is_number() || v.get<double>() < lo || v.get<double>() > hi) {
        throw bad("a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
      dst = v.get<double>();
    };
    auto boolean = [&](bool& dst) {
      if (!v.is_boolean()) throw bad("true or false");
      dst = v.get<bool>();
    };
    if (k == "model") {
      json merged = c.model.toJson();
      if (!v.is_object()) throw bad("an object");
      for (auto m = v.begin(); m != v.end(); ++m) merged[m.key()] = m.value();
      c.model = agent::ModelConfig::fromJson(merged);
    } else if (k == "policy") {
      if (!v.is_string()) throw bad("\"base\" or \"asa\"");
      c.policy = parsePolicy(v.get<std::string>());
      if (c.policy == Policy::MC) throw InvalidArgument("train config key 'policy': mc is a test-time policy; train base");
    } else if (k == "iterations") integer(c.iterations, 0);
    else if (k == "batch_size") integer(c.batchSize, 1, kMaxBatchSize);
    else if (k == "learning_rate") number(c.learningRate, 0, 1);
    else if (k == "ml_weight") number(c.mlWeight, 0, 1e6);
    else if (k == "reinforce") boolean(c.reinforce);
    else if (k == "gamma") number(c.gamma, 0, 1);
    else if (k == "entropy_weight") number(c.entropyWeight, 0, 1e6);
    else if (k == "grad_clip") number(c.gradClip, 0, 1e12);
    else if (k == "max_actions") integer(c.maxActions, 1, kMaxActions);
    else if (k == "ask_reward") number(c.askReward, -1e6, 1e6);
    else if (k == "shaping") boolean(c.shaping);
    else if (k == "ask_imitation") boolean(c.askImitation);
    else if (k == "ask_imitation_gap") number(c.askImitationGap, 0, 1);
    else if (k == "max_questions") integer(c.maxQuestions, 0);
    else if (k == "noise") number(c.noise, 0, 1);
    else if (k == "fine_tune_cnn") boolean(c.fineTuneCnn);
    else if (k == "cnn_learning_rate") number(c.cnnLearningRate, 0, 1);
    else if (k == "eval_every") integer(c.evalEvery, 1);
    else if (k == "eval_episodes") integer(c.evalEpisodes, 0);
    else if (k == "seed") {
      if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0)) throw bad("an integer >= 0");
      c.seed = v.get<uint64_t>();
    } else if (k == "threads") integer(c.threads, 0);
    else if (k == "max_minutes") number(c.maxMinutes, 0, 1e9);
    else throw InvalidArgument("train config: unknown key '" + k + "'");
  }
  if (!c.askImitation) {
    if (j.contains("ask_imitation_gap") && c.askImitationGap > 0) {
      throw InvalidArgument("train config key 'ask_imitation_gap': labels the ask imitation, so it needs "
                            "\"ask_imitation\": true");
    }
    c.askImitationGap = 0;
  }
  return c;
}

TrainConfig TrainConfig::fromJson(const nlohmann::json& j) { return fromJson(j, TrainConfig{}); }

TrainConfig TrainConfig::loadFile(const std::string& path, TrainConfig base) {
  const json j = parseJson(readFile(path), path);
  try {
    return fromJson(j, std::move(base));
  } catch (const InvalidArgument& e) {
    throw FormatError(path, "config", e.what());
  }
}

EvalOptions validationOptions(const TrainConfig& c) {
  EvalOptions e;
  e.policy = c.policy;
  e.maxQuestions = c.maxQuestions;
  e.maxActions = c.maxActions;
  e.noise = c.noise;  // an agent trained for a noisy oracle is chosen under it
  e.seed = c.seed;
  return e;
}

RolloutOptions TrainConfig::rolloutOptions(Feedback feedback) const {
  RolloutOptions o;
  static_cast<ActingOptions&>(o) = *this;
  o.askImitation = policy == Policy::ASA && askImitation;
  o.shaping = policy == Policy::ASA && shaping;
  o.feedback = feedback;
  o.computeLoss = true;
  return o;
}

namespace {

const char* kCsvColumns[] = {"iteration", "ml_loss", "policy_loss", "critic_loss", "entropy", "mean_reward",
                             "train_questions", "seconds", "val_sr", "val_spl", "val_ne", "val_questions"};

}  // namespace

IterationResult trainIteration(agent::EnvDropModel& model, torch::optim::Optimizer& optim, const TrainConfig& config,
                               const AgentWorld& world, const std::vector<const agent::EnvEpisode*>& batch,
                               std::mt19937_64& rng) {
  const RolloutOptions teacherOpt = config.rolloutOptions(Feedback::Teacher);
  const RolloutOptions sampleOpt = config.rolloutOptions(Feedback::Sample);

  optim.zero_grad();
  IterationResult r;
  torch::Tensor loss = torch::zeros({});
  // The encoder's backward pass runs once after the decoder's (agent::EncoderBackward).
  agent::EncoderBackward encoderBackward(encodeBatch(model, batch));
  const auto& enc = encoderBackward.decoderInput();
  if (config.mlWeight > 0) {
    r.teacher = rollout(model, world, batch, enc, teacherOpt, rng);
    loss = loss + r.teacher.loss * config.mlWeight;
  }
  if (config.reinforce) {
    r.sample = rollout(model, world, batch, enc, sampleOpt, rng);
    loss = loss + r.sample.loss;
    if (r.sample.askLoss.defined()) loss = loss + r.sample.askLoss * config.mlWeight;
  }
  loss.backward();
  encoderBackward.run();
  reduceGradients(optim, 1.0 / ranks().size);  // mpirun: the whole batch's gradient (mean of the ranks')
  torch::nn::utils::clip_grad_norm_(model->parameters(), config.gradClip);
  if (config.fineTuneCnn && world.pixels) torch::nn::utils::clip_grad_norm_(world.pixels->cnn()->parameters(), config.gradClip);
  optim.step();
  return r;
}

void setUpTrainingProcess(const TrainConfig& config) {
  agent::setComputeThreads(config.threads);
#if defined(__GLIBC__)
  // Serve the large tensors from the heap (32 MiB is glibc's cap) and never trim it, so
  // memory freed after a backward pass is reused by the next iteration instead of being
  // unmapped and faulted in again.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
#endif
}

TrainSummary trainAgent(const TrainConfig& configIn, const TrainData& data, const std::string& outDir, bool resume,
                        const std::string& init, bool progress) {
  if (data.train.empty()) throw InvalidArgument("training: no training episodes");
  // mpirun (docs/SCALING.md): each rank trains on its slice of every batch and the gradients
  // are averaged; rank 0 alone validates and writes the run folder.
  const RankInfo& rk = ranks();
  const bool writer = rk.rank == 0;
  fs::create_directories(outDir);
  if (writer) removeStaleTemporaries(outDir);  // a killed run's
  const std::string ckptPath = joinPath(outDir, "checkpoint.pt");
  const std::string logPath = joinPath(outDir, "log.jsonl");
  const std::string csvPath = joinPath(outDir, "log.csv");
  TrainConfig config = configIn;
  std::mt19937_64 rng(config.seed);
  int startIter = 0;
  double bestSr = -1;
  int bestIter = 0;
  double elapsedBefore = 0;
  if (resume) {
    const json st = readCheckpointState(ckptPath, "model");
    try {
      config = TrainConfig::fromJson(st.at("config"));
      setRngState(rng, st.at("rng").get<std::string>());
      startIter = st.at("iteration").get<int>();
      bestSr = st.value("best_sr", -1.0);
      bestIter = st.value("best_iteration", 0);
      elapsedBefore = st.value("seconds", 0.0);
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(ckptPath, "state", e.what());
    } catch (const InvalidArgument& e) {
      throw FormatError(ckptPath, "state", e.what());
    }
    config.iterations = configIn.iterations;  // the caller decides where the resumed run ends
    config.maxMinutes = configIn.maxMinutes;
  }

  requireBatchSplits("training", configIn.batchSize);
  requireSameSettings("agent train", config.toJson().dump() + "\nout " + outDir + "\nresume " + std::to_string(resume) +
                                         "\ninit " + init + "\ntrain episodes " + std::to_string(data.train.size()) +
                                         "\nval episodes " + std::to_string(data.val.size()) + "\n");

  torch::manual_seed(config.seed);
  setUpTrainingProcess(config);
  agent::EnvDropModel model(config.model);
  // End to end: the CNN is frozen, or trained in its own parameter group and checkpointed with
  // the agent (one module holding both).
  const std::shared_ptr<agent::PixelInput> pixels = data.world.pixels;
  if (config.fineTuneCnn && !pixels) {
    throw InvalidArgument("train config key 'fine_tune_cnn': needs end-to-end input (rendered views and a CNN)");
  }
  if (pixels) {
    for (auto& p : pixels->cnn()->parameters()) p.set_requires_grad(config.fineTuneCnn);
  }
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(model->parameters(), std::make_unique<torch::optim::RMSpropOptions>(config.learningRate));
  if (config.fineTuneCnn) {
    groups.emplace_back(pixels->cnn()->parameters(), std::make_unique<torch::optim::RMSpropOptions>(config.cnnLearningRate));
  }
  torch::optim::RMSprop optim(std::move(groups), torch::optim::RMSpropOptions(config.learningRate));
  torch::nn::Module joint;
  joint.register_module("agent", model.ptr());
  if (config.fineTuneCnn) joint.register_module("cnn", pixels->cnn().ptr());
  torch::nn::Module& saved = config.fineTuneCnn ? joint : *model;
  auto saveCnn = [&](const std::string& name, const std::string& doc) {
    if (!config.fineTuneCnn) return;
    agent::NetSpec spec = pixels->cnn()->toSpec();
    spec.name = name;
    agent::writeOnnx(spec, joinPath(outDir, name + ".onnx"), doc);
    const features::Preprocess& pre = pixels->preprocess();
    const json sidecar = {{"model", name + ".onnx"},
                          {"feature_dim", spec.featureDim()},
                          {"fine_tuned", doc},
                          {"preprocess", {{"resize", spec.inputSize}, {"crop", spec.inputSize}, {"bgr", pre.bgr},
                                          {"mean", pre.mean}, {"std", pre.std}, {"scale", pre.scale}}}};
    writeFileAtomic(joinPath(outDir, name + ".json"), sidecar.dump(2) + "\n");
  };

  if (resume) {
    restoreCheckpoint(ckptPath, "model", saved, optim);
    if (writer) {
      truncateLog(logPath, startIter, false);
      truncateLog(csvPath, startIter, true);
    }
  } else {
    if (!init.empty()) {
      auto loaded = agent::loadAgent(init);
      if (loaded.meta["model"] != model->config().toJson()) {
        throw InvalidArgument("--init " + init + ": its model config " + loaded.meta["model"].dump() +
                              " differs from the training config's " + model->config().toJson().dump());
      }
      torch::NoGradGuard g;
      auto src = loaded.model->named_parameters();
      for (auto& p : model->named_parameters()) p.value().copy_(src[p.key()]);
    }
    if (writer) {
      writeFileAtomic(joinPath(outDir, "config.json"), config.toJson().dump(2) + "\n");
      writeFileAtomic(logPath, "");
      std::string header;
      for (const char* c : kCsvColumns) header += std::string(header.empty() ? "" : ",") + c;
      writeFileAtomic(csvPath, header + "\n");
    }
  }
  broadcastModule(saved);
  if (rk.rank > 0) {  // other dropout masks and samples than rank 0's rows
    torch::manual_seed(config.seed + uint64_t(rk.rank));
    rng.seed(config.seed + 0x9E3779B97F4A7C15ull * uint64_t(rk.rank));
  }

  std::optional<AppendLog> log, csv;
  if (writer) {
    log.emplace(logPath);
    csv.emplace(csvPath);
  }

  auto saveCheckpoint = [&](int iteration, double seconds) {
    if (!writer) return;
    writeCheckpoint(ckptPath, "model", saved, optim,
                    {{"config", config.toJson()}, {"iteration", iteration}, {"rng", rngState(rng)},
                     {"best_sr", bestSr}, {"best_iteration", bestIter}, {"seconds", seconds}});
  };
  auto agentMeta = [&](int iteration, const tasks::MetricSummary* val) {
    json m = {{"policy", policyName(config.policy)}, {"iteration", iteration}, {"train_config", config.toJson()}};
    if (val) m["val"] = {{"sr", val->successRate}, {"spl", val->spl}, {"ne", val->navError}, {"questions", val->questions}};
    return m;
  };

  std::vector<agent::EnvEpisode> valEps = data.val;
  if (config.evalEpisodes > 0 && int(valEps.size()) > config.evalEpisodes) valEps.resize(size_t(config.evalEpisodes));
  const EvalOptions valOpt = validationOptions(config);

  TrainSummary summary;
  Stopwatch clock;
  ProgressBar bar("train " + policyName(config.policy) + (rk.size > 1 ? " (" + std::to_string(rk.size) + " ranks)" : ""),
                  size_t(config.iterations), progress && writer);
  bar.resumeAt(size_t(startIter));
  std::vector<size_t> perm;
  int64_t permEpoch = -1;
  model->train();
  int iter = startIter;
  for (; iter < config.iterations; ++iter) {
    // Rank 0's clock decides for every rank.
    if (config.maxMinutes > 0 && rankZeroSays(clock.seconds() > config.maxMinutes * 60)) break;
    const auto batch = rankRows(batchOf(data.train, config.seed, iter, config.batchSize, perm, permEpoch));
    auto step = trainIteration(model, optim, config, data.world, batch, rng);
    RolloutResult& t = step.teacher;
    RolloutResult& s = step.sample;
    if (rk.size > 1) {  // the whole batch's figures: means of the ranks' means, questions summed
      double v[6] = {t.mlLoss, s.policyLoss, s.criticLoss, s.entropy, s.meanReward, double(s.questions)};
      allReduceSum(v, 6);
      t.mlLoss = v[0] / rk.size;
      s.policyLoss = v[1] / rk.size;
      s.criticLoss = v[2] / rk.size;
      s.entropy = v[3] / rk.size;
      s.meanReward = v[4] / rk.size;
      s.questions = int(v[5]);
    }
    const double rows = double(batch.size()) * rk.size;  // the whole batch

    const int done = iter + 1;
    json line = {{"iteration", done},          {"ml_loss", t.mlLoss},         {"policy_loss", s.policyLoss},
                 {"critic_loss", s.criticLoss}, {"entropy", s.entropy},       {"mean_reward", s.meanReward},
                 {"train_questions", double(s.questions) / rows},
                 {"seconds", elapsedBefore + clock.seconds()}};
    std::string valCsv = ",,,";
    const bool evalNow = done % config.evalEvery == 0 || done == config.iterations;
    if (evalNow && data.valTasks && !valEps.empty()) {
      // mpirun: the validation batches shared by the ranks, every rank with the same summary.
      const auto r = evaluateAgentSharded(model, data.world, valEps, *data.valTasks, valOpt);
      summary.lastVal = r.summary;
      line["val_sr"] = r.summary.successRate;
      line["val_spl"] = r.summary.spl;
      line["val_ne"] = r.summary.navError;
      line["val_questions"] = r.summary.questions;
      std::ostringstream v;
      v << r.summary.successRate << "," << r.summary.spl << "," << r.summary.navError << "," << r.summary.questions;
      valCsv = v.str();
      if (r.summary.successRate > bestSr) {
        bestSr = r.summary.successRate;
        bestIter = done;
        if (writer) {
          agent::saveAgent(joinPath(outDir, "best.pt"), model, agentMeta(done, &r.summary));
          saveCnn("best_cnn", "fine-tuned with the agent of best.pt (iteration " + std::to_string(done) + ")");
        }
      }
    }
    if (writer) log->appendLine(line.dump());
    std::ostringstream row;
    row << done << "," << t.mlLoss << "," << s.policyLoss << "," << s.criticLoss << "," << s.entropy << ","
        << s.meanReward << "," << double(s.questions) / rows << "," << elapsedBefore + clock.seconds()
        << "," << valCsv;
    if (writer) csv->appendLine(row.str());
    if (evalNow) saveCheckpoint(done, elapsedBefore + clock.seconds());
    bar.update(size_t(done));
  }
  bar.finish();
  saveCheckpoint(iter, elapsedBefore + clock.seconds());
  if (!writer) {
    summary.iterations = iter;
    return summary;
  }
  agent::saveAgent(joinPath(outDir, "last.pt"), model, agentMeta(iter, nullptr));
  saveCnn("last_cnn", "fine-tuned with the agent of last.pt (iteration " + std::to_string(iter) + ")");
  if (bestSr < 0) {
    agent::saveAgent(joinPath(outDir, "best.pt"), model, agentMeta(iter, nullptr));
    saveCnn("best_cnn", "fine-tuned with the agent of best.pt (iteration " + std::to_string(iter) + ")");
  }
  summary.iterations = iter;
  summary.seconds = elapsedBefore + clock.seconds();
  summary.bestSuccess = bestSr;
  summary.bestIteration = bestIter;
  return summary;
}

}  // namespace justask::train
