// Agents with tiny configs, on a tiny procedural dataset and (as *OnR2R) on real R2R data:
// imitation overfits a handful of episodes, MC asks more as epsilon grows, the noisy oracle,
// ASA's ask cost, resume == uninterrupted training.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "justask/agent/model_io.h"
#include "justask/agent/nav_env.h"
#include "justask/core/blas_kernels.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/navgraph/camera.h"
#include "justask/train/evaluate.h"
#include "justask/train/experiments.h"
#include "justask/train/exploration_experiment.h"
#include "justask/train/report.h"
#include "justask/train/speaker_trainer.h"
#include "justask/train/trainer.h"
#include "procedural_data.h"
#include "test_util.h"

namespace {

using namespace justask;
using namespace justask::train;
using justask::testing::DataSource;
using justask::testing::freshDir;
using justask::testing::messageOf;

// The first two columns (iteration, loss) of every line of a run's log.csv: what a resumed
// run must repeat exactly (the seconds differ).
std::vector<std::string> iterationAndLoss(const std::string& csv) {
  std::ifstream in(csv);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l.substr(0, l.find(",", l.find(",") + 1)));
  return out;
}

// The first `paths` tasks of the data's task file with their scans.
struct Fixture {
  std::shared_ptr<const navgraph::NavGraphSet> graphs;
  tasks::TaskSet tasks;
  tasks::Vocab vocab{{"<PAD>", "<UNK>", "<EOS>", "<BOS>"}};
  AgentWorld world;
  std::vector<agent::EnvEpisode> episodes;

  Fixture(const DataSource& data, size_t paths) {
    const auto all = tasks::TaskSet::load(data.tasks);
    std::set<std::string> scans;
    for (size_t i = 0; i < paths; ++i) {
      tasks.add(all.tasks()[i]);
      scans.insert(all.tasks()[i].scan);
    }
    graphs = std::make_shared<const navgraph::NavGraphSet>(
        navgraph::NavGraphSet::load(data.connectivity, {scans.begin(), scans.end()}));
    world.graphs = graphs;
    world.candidates = std::make_shared<const navgraph::CandidateIndex>(graphs);
    vocab = tasks::Vocab::load(data.vocab);
    episodes = agent::prepareEpisodes(tasks, *graphs, vocab);
  }

  TrainConfig tinyConfig() const {
    TrainConfig c;
    c.model.vocabSize = vocab.size();
    c.model.featureSize = 0;
    c.model.wordEmbedding = 32;
    c.model.hidden = 64;
    c.model.actionEmbedding = 16;
    c.model.dropout = 0;
    c.model.featureDropout = 0;
    c.batchSize = int(episodes.size());
    c.learningRate = 3e-3;
    c.threads = 1;
    c.evalEvery = 1000000;
    return c;
  }

  // Imitation alone (weight 1), long enough to learn the handful of episodes by heart.
  TrainConfig overfitConfig() const {
    TrainConfig c = tinyConfig();
    c.mlWeight = 1.0;
    c.reinforce = false;
    c.iterations = 150;
    return c;
  }

  TrainData data() const {
    TrainData d;
    d.world = world;
    d.trainTasks = &tasks;
    d.valTasks = &tasks;
    d.train = episodes;
    d.val = episodes;
    return d;
  }

  EvalResult eval(const std::string& agentFile, EvalOptions o = {}) const {
    auto a = agent::loadAgent(agentFile);
    return evaluateAgent(a.model, world, episodes, tasks, o);
  }
};

JUSTASK_DATA_TEST(AgentTraining, ImitationOverfitsAHandfulOfEpisodes) {
  Fixture f(data, 4);
  TrainConfig c = f.overfitConfig();
  c.evalEvery = 50;
  const std::string out = freshDir(data.name + "_agent_overfit");
  justask::setBlasThreads(2);  // OpenBLAS's own pool, as with OPENBLAS_NUM_THREADS unset on 2 cores
  const auto s = trainAgent(c, f.data(), out, false, "", false);
  EXPECT_EQ(s.iterations, 150);
  EXPECT_EQ(justask::blasThreads(), 1) << "a one-thread training runs OpenBLAS on one thread too";
  const auto r = f.eval(out + "/last.pt");
  EXPECT_EQ(r.summary.episodes, f.episodes.size());
  EXPECT_DOUBLE_EQ(r.summary.successRate, 1.0);
  EXPECT_DOUBLE_EQ(r.summary.questions, 0.0);
  EXPECT_TRUE(std::filesystem::exists(out + "/best.pt"));
  EXPECT_TRUE(std::filesystem::exists(out + "/log.csv"));
}

JUSTASK_DATA_TEST(AgentTraining, TeacherFollowsTheEpisodesOwnPathDetoursIncluded) {
  Fixture f(data, 3);
  // A traversed trajectory with a detour (start, next, start, next, ..., goal), as human-guided
  // exploration produces: imitation must follow it, not the shortest path.
  std::vector<agent::EnvEpisode> eps = f.episodes;
  for (auto& e : eps) {
    std::vector<int> p = {e.path[0], e.path[1]};
    p.insert(p.end(), e.path.begin(), e.path.end());
    e.path = p;
  }
  TrainConfig c = f.tinyConfig();
  agent::EnvDropModel model(c.model);
  std::vector<const agent::EnvEpisode*> batch;
  for (const auto& e : eps) batch.push_back(&e);
  RolloutOptions o;
  o.feedback = Feedback::Teacher;
  std::mt19937_64 rng(1);
  torch::NoGradGuard noGrad;
  const auto r = rollout(model, f.world, batch, o, rng);
  for (size_t i = 0; i < eps.size(); ++i) {
    const auto& g = f.graphs->at(eps[i].scan);
    ASSERT_EQ(r.trajectories[i].path.size(), eps[i].path.size());
    for (size_t k = 0; k < eps[i].path.size(); ++k) EXPECT_EQ(r.trajectories[i].path[k].viewpoint, g.viewpoint(eps[i].path[k]).id);
  }
}

JUSTASK_DATA_TEST(AgentTraining, ModelConfusionAsksMoreAsEpsilonGrows) {
  Fixture f(data, 8);
  TrainConfig c = f.tinyConfig();
  c.iterations = 20;
  const std::string out = freshDir(data.name + "_agent_mc");
  trainAgent(c, f.data(), out, false, "", false);
  double last = -1;
  std::vector<double> qs;
  for (double eps : {0.0, 0.1, 0.3, 0.5, 0.9, 1.01}) {
    EvalOptions o;
    o.policy = Policy::MC;
    o.epsilon = eps;
    const auto r = f.eval(out + "/last.pt", o);
    qs.push_back(r.summary.questions);
    // "Asks more" is the share of actions that are questions (the paper's ask percentage).
    // Questions per episode need not grow: following more answers also shortens the episodes
    // (here 6.4 questions in 11.9 moves at epsilon 0.5, 6.2 in 8.8 at 0.9, one OpenBLAS thread).
    EXPECT_GE(r.summary.askPercentage, last) << "epsilon " << eps;
    last = r.summary.askPercentage;
    // Every question is an ask event recorded at a trajectory entry where the agent stood.
    for (const auto& t : r.trajectories) {
      for (const auto& a : t.asks) EXPECT_EQ(t.path[size_t(a.step)].viewpoint, a.viewpoint);
    }
  }
  EXPECT_EQ(qs.front(), 0.0);
  EXPECT_GT(qs.back(), qs.front());
  // Asking at every step with a perfect oracle walks the shortest path.
  EvalOptions always;
  always.policy = Policy::MC;
  always.epsilon = 1.01;
  always.maxQuestions = 100;
  EXPECT_DOUBLE_EQ(f.eval(out + "/last.pt", always).summary.successRate, 1.0);
}

JUSTASK_DATA_TEST(AgentTraining, OracleWithFullNoiseNeverGivesTheShortestPathAction) {
  Fixture f(data, 6);
  const agent::Oracle exact(0.0), noisy(1.0), half(0.5);
  std::mt19937_64 rng(7);
  int checked = 0, halfDiffers = 0, nearerCount = 0;
  double nearer = 0, uniform = 0;
  int uniformCount = 0;
  for (const auto& e : f.episodes) {
    const auto& g = f.graphs->at(e.scan);
    for (int vp : e.path) {
      for (int h = 0; h < 12; h += 5) {
        const auto& cl = f.world.candidates->get(e.scan, vp, h);
        const int sh = agent::Oracle::shortestAction(g, vp, e.goal(), cl);
        ASSERT_GE(sh, 0);
        for (size_t i = 0; sh < int(cl.size()) && i < cl.size(); ++i) {
          if (int(i) == sh) continue;
          uniform += std::fabs(navgraph::wrapToPi(cl[i].heading - cl[size_t(sh)].heading));
          ++uniformCount;
        }
        EXPECT_EQ(exact.answer(g, vp, e.goal(), cl, rng), sh);
        for (int k = 0; k < 20; ++k) {
          const int a = noisy.answer(g, vp, e.goal(), cl, rng);
          EXPECT_NE(a, sh);
          EXPECT_GE(a, 0);
          EXPECT_LE(a, int(cl.size()));
          // STOP is never the wrong answer to "which way?" unless it is the only other action.
          if (sh < int(cl.size()) && cl.size() > 1) {
            EXPECT_LT(a, int(cl.size()));
            if (a < int(cl.size())) nearer += std::fabs(navgraph::wrapToPi(cl[size_t(a)].heading - cl[size_t(sh)].heading));
            ++nearerCount;
          }
          halfDiffers += half.answer(g, vp, e.goal(), cl, rng) != sh;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_NEAR(double(halfDiffers) / checked, 0.5, 0.08);
  // softmax(-|angle|): wrong answers lie nearer the right direction than a uniform pick does.
  ASSERT_GT(nearerCount, 50);
  EXPECT_LT(nearer / nearerCount, 0.9 * uniform / uniformCount);
  EXPECT_NE(messageOf<InvalidArgument>([] { agent::Oracle bad(1.5); }), "no error");
}

JUSTASK_DATA_TEST(AgentTraining, AskImitationAsksWhereTheAgentsOwnMoveIsWrong) {
  Fixture f(data, 4);
  TrainConfig c = f.overfitConfig();
  const std::string out = freshDir(data.name + "_agent_ask_imitation");
  trainAgent(c, f.data(), out, false, "", false);
  ASSERT_DOUBLE_EQ(f.eval(out + "/last.pt").summary.successRate, 1.0);
  std::vector<const agent::EnvEpisode*> batch;
  for (const auto& e : f.episodes) batch.push_back(&e);
  RolloutOptions o;
  o.feedback = Feedback::Teacher;
  o.policy = Policy::ASA;
  o.askImitation = true;
  o.computeLoss = true;
  auto teacherQuestions = [&](agent::EnvDropModel& model) {
    std::mt19937_64 rng(1);
    model->eval();
    const auto r = rollout(model, f.world, batch, o, rng);
    EXPECT_TRUE(std::isfinite(r.mlLoss));
    size_t asks = 0;
    for (size_t i = 0; i < f.episodes.size(); ++i) {  // questions never change the teacher's path
      const auto& g = f.graphs->at(f.episodes[i].scan);
      const auto& t = r.trajectories[i];
      EXPECT_EQ(t.path.size(), f.episodes[i].path.size());
      for (size_t k = 0; k < t.path.size() && k < f.episodes[i].path.size(); ++k) {
        EXPECT_EQ(t.path[k].viewpoint, g.viewpoint(f.episodes[i].path[k]).id);
      }
      asks += t.asks.size();
    }
    EXPECT_EQ(size_t(r.questions), asks);
    return r.questions;
  };
  // The overfit agent's greedy move is right at every step of the path: no question to imitate.
  auto trained = agent::loadAgent(out + "/last.pt");
  EXPECT_EQ(teacherQuestions(trained.model), 0);
  // An untrained agent is wrong at most steps: the teacher asks there.
  agent::EnvDropModel fresh(c.model);
  EXPECT_GT(teacherQuestions(fresh), int(f.episodes.size()));
  // The sampled rollout's ask loss: a finite, positive cross entropy with a gradient.
  RolloutOptions so = o;
  so.feedback = Feedback::Sample;
  std::mt19937_64 rng(2);
  fresh->train();
  const auto s = rollout(fresh, f.world, batch, so, rng);
  ASSERT_TRUE(s.askLoss.defined());
  EXPECT_TRUE(std::isfinite(s.askLoss.item<double>()));
  EXPECT_GT(s.askLoss.item<double>(), 0.0);
  EXPECT_TRUE(s.askLoss.requires_grad());
  // Labelled by confusion instead (askImitationGap): the overfit agent, right everywhere, is
  // still asked to ask where its top-two gap is below the threshold. A gap of 1 covers every
  // decision (each step of the path, the cap of questions aside); a vanishing one none.
  o.askImitationGap = 1.0;
  const int everywhere = teacherQuestions(trained.model);
  int decisions = 0;
  for (const auto& e : f.episodes) decisions += std::min(int(e.path.size()), o.maxQuestions);
  EXPECT_EQ(everywhere, decisions);
  o.askImitationGap = 1e-12;
  EXPECT_EQ(teacherQuestions(trained.model), 0);
  EXPECT_EQ(teacherQuestions(fresh), 0);
  // With answer noise the imitation's questions get the noisy oracle's answers (C = 1: always
  // wrong) and the teacher leads back from where they go: the first answer leaves the path, and
  // once the questions are spent (or a wrong STOP ends it) the teacher's moves reach the goal.
  o.askImitationGap = 1.0;
  o.noise = 1.0;
  std::mt19937_64 noisyRng(3);
  const auto noisy = rollout(trained.model, f.world, batch, o, noisyRng);
  EXPECT_TRUE(std::isfinite(noisy.mlLoss));
  int atGoal = 0;
  for (size_t i = 0; i < f.episodes.size(); ++i) {
    const auto& e = f.episodes[i];
    const auto& g = f.graphs->at(e.scan);
    const auto& t = noisy.trajectories[i];
    ASSERT_FALSE(t.asks.empty());
    EXPECT_EQ(t.asks[0].step, 0);
    EXPECT_NE(t.asks[0].answer, g.viewpoint(e.path[1]).id);
    EXPECT_LE(int(t.asks.size()), o.maxQuestions);  // fewer where a wrong answer was STOP (one move)
    atGoal += t.path.back().viewpoint == g.viewpoint(e.goal()).id;
  }
  EXPECT_GE(atGoal, int(f.episodes.size()) / 2);
  // Once a wrong answer has been followed, every decision is labelled ask (until the questions
  // run out): the untrained agent, labelled by a small confusion gap, asks at some decisions
  // with exact answers; with C = 1 its first question's answer is wrong, and from there it asks
  // at every decision (consecutive path steps) up to the cap.
  o.askImitationGap = 0.02;
  o.noise = 0;
  const int exactQuestions = teacherQuestions(fresh);
  o.noise = 1.0;
  std::mt19937_64 misledRng(4);
  const auto misled = rollout(fresh, f.world, batch, o, misledRng);
  int capped = 0;
  for (const auto& t : misled.trajectories) {
    for (size_t k = 1; k < t.asks.size(); ++k) EXPECT_EQ(t.asks[k].step, t.asks[k - 1].step + 1);
    capped += int(t.asks.size()) == o.maxQuestions;
  }
  EXPECT_GT(capped, 0);
  EXPECT_GT(misled.questions, exactQuestions);
}

JUSTASK_DATA_TEST(AgentTraining, AskAgentWithALargeAskCostAsksLess) {
  Fixture f(data, 8);
  auto questions = [&](double rAsk, const std::string& name) {
    TrainConfig c = f.tinyConfig();
    c.policy = Policy::ASA;
    c.askReward = rAsk;
    c.askImitation = false;  // the cost's effect through the A2C returns alone
    // 120 iterations: at 60 the cheap agent of seed 1 had not yet learnt to ask once the GEMMs ran
    // on one OpenBLAS thread (another summation order); at 120 seeds 1-3 ask 2.6 to 4.7 times.
    c.iterations = 120;
    c.mlWeight = 0.2;
    const std::string out = freshDir(data.name + "_" + name);
    trainAgent(c, f.data(), out, false, "", false);
    EvalOptions o;
    o.policy = Policy::ASA;
    return f.eval(out + "/last.pt", o).summary.questions;
  };
  const double cheap = questions(0.0, "agent_asa_cheap");
  const double costly = questions(3.0, "agent_asa_costly");
  EXPECT_LT(costly, cheap) << "questions per episode: r_ask 0 -> " << cheap << ", r_ask 3 -> " << costly;
}

JUSTASK_DATA_TEST(AgentTraining, ResumeAfterAStopEqualsAnUninterruptedRun) {
  Fixture f(data, 4);
  TrainConfig c = f.tinyConfig();
  c.model.dropout = 0.3;  // RNG state matters
  c.batchSize = 5;        // batches straddle epochs
  c.iterations = 8;
  c.evalEvery = 4;
  const std::string full = freshDir(data.name + "_agent_full");
  trainAgent(c, f.data(), full, false, "", false);
  const std::string part = freshDir(data.name + "_agent_part");
  TrainConfig first = c;
  first.iterations = 4;
  trainAgent(first, f.data(), part, false, "", false);
  // A kill leaves a torn log line after the checkpoint; resume drops it.
  { std::ofstream(part + "/log.jsonl", std::ios::app) << "{\"iteration\": 5, \"ml_lo"; }
  trainAgent(c, f.data(), part, true, "", false);
  auto a = agent::loadAgent(full + "/last.pt");
  auto b = agent::loadAgent(part + "/last.pt");
  auto pa = a.model->named_parameters();
  auto pb = b.model->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) {
    EXPECT_LE((p.value() - pb[p.key()]).abs().max().item<double>(), 1e-6) << p.key();
  }
  EXPECT_EQ(justask::readFile(full + "/log.csv").size() > 0, true);
  // Same log lines except the wall-clock seconds: compare the iteration and loss columns.
  EXPECT_EQ(iterationAndLoss(full + "/log.csv"), iterationAndLoss(part + "/log.csv"));
}

JUSTASK_DATA_TEST(AgentTraining, ExperimentsWriteRowsAndTheReportPlotsThem) {
  Fixture f(data, 4);
  TrainConfig c = f.tinyConfig();
  c.iterations = 5;
  const std::string dir = freshDir(data.name + "_agent_experiments");
  trainAgent(c, f.data(), dir + "/base", false, "", false);
  TrainConfig a = c;
  a.policy = Policy::ASA;
  trainAgent(a, f.data(), dir + "/asa", false, dir + "/base/last.pt", false);
  auto base = agent::loadAgent(dir + "/base/last.pt");
  auto asa = agent::loadAgent(dir + "/asa/last.pt");
  EXPECT_EQ(asa.meta["policy"], "asa");
  const auto mc = mcSweep(base.model, f.world, f.episodes, f.tasks, {0.1, 0.5});
  ASSERT_EQ(mc["rows"].size(), 3u);
  EXPECT_EQ(mc["rows"][0]["policy"], "base");
  EXPECT_DOUBLE_EQ(mc["rows"][2]["epsilon"].get<double>(), 0.5);
  EXPECT_GE(mc["rows"][2]["questions"].get<double>(), mc["rows"][1]["questions"].get<double>());
  std::vector<std::pair<double, agent::EnvDropModel>> agents{{0.1, asa.model}};
  const auto as = asaSweep(agents, f.world, f.episodes, f.tasks);
  ASSERT_EQ(as["rows"].size(), 1u);
  // The ASA agent runs at every C, one trained under C = 0.4 (here the same model, labelled so)
  // only at 0.4.
  NoiseSweepAsa exact{0.1, 0.0, asa.model};
  std::vector<NoiseSweepAsa> underNoise{{0.1, 0.4, asa.model}};
  const auto noise = noiseSweep(base.model, 0.5, exact, underNoise, f.world, f.episodes, f.tasks, {0.0, 0.4});
  ASSERT_EQ(noise["rows"].size(), 5u);
  EXPECT_EQ(noise["rows"][1]["trained_noise"].get<double>(), 0.0);
  EXPECT_EQ(noise["rows"][2]["policy"], "mc");
  EXPECT_FALSE(noise["rows"][3].contains("under_noise"));
  EXPECT_EQ(noise["rows"][4]["trained_noise"].get<double>(), 0.4);
  EXPECT_TRUE(noise["rows"][4]["under_noise"].get<bool>());
  EXPECT_EQ(noise["rows"][4]["sr"], noise["rows"][3]["sr"]);  // same model, same noise draws
  justask::writeFileAtomic(dir + "/mc.json", mc.dump());
  justask::writeFileAtomic(dir + "/asa.json", as.dump());
  justask::writeFileAtomic(dir + "/noise.json", noise.dump());
  const std::string html = renderReport(dir, "test report");
  EXPECT_NE(html.find("Figure 4"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("mc_sweep"), std::string::npos);
  EXPECT_NE(html.find("noise_sweep"), std::string::npos);
  EXPECT_NE(html.find("ASA trained under each C"), std::string::npos);
  EXPECT_NE(html.find("trained at C=0.40"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http://") == std::string::npos || html.find("xmlns=\"http://www.w3.org/2000/svg\"") != std::string::npos, true);
  EXPECT_NE(messageOf<InvalidArgument>([&] { renderReport(freshDir(data.name + "_agent_empty_report")); }).find("nothing to report"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { parseNumberList("0.1,x", "--epsilons"); }).find("--epsilons"), std::string::npos);
}

TEST(AgentTraining, ConfigErrorsNameTheKey) {
  // Negative, wrapping and absurd sizes: refused before training starts, with the key.
  EXPECT_EQ(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"iterations", -1}}); }),
            "train config key 'iterations': expected an integer >= 0, got -1");
  EXPECT_EQ(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"iterations", 4294967296LL}}); }),
            "train config key 'iterations': expected an integer >= 0, got 4294967296");
  EXPECT_EQ(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"eval_every", 18446744073709551615ULL}}); }),
            "train config key 'eval_every': expected an integer >= 1, got 18446744073709551615");
  EXPECT_EQ(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"batch_size", 100000000}}); }),
            "train config key 'batch_size': expected an integer in [1, 4096], got 100000000");
  EXPECT_NE(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"iterashuns", 3}}); }).find("iterashuns"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"gamma", 3}}); }).find("gamma"), std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"model", {{"hidden", -3}}}}); }).find("hidden"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"policy", "mc"}}); }).find("test-time"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"ask_imitation", "yes"}}); }).find("ask_imitation"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"ask_imitation_gap", 2}}); }).find("ask_imitation_gap"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { TrainConfig::fromJson({{"ask_imitation", false}, {"ask_imitation_gap", 0.1}}); })
                .find("needs \"ask_imitation\": true"),
            std::string::npos);
  // The default ASA imitates asking where it is confused (gap 0.1); without the ask imitation
  // the gap reads 0, so the config's JSON reads back the same.
  const auto d = TrainConfig::fromJson(nlohmann::json::object());
  EXPECT_TRUE(d.askImitation);
  EXPECT_DOUBLE_EQ(d.askImitationGap, 0.1);
  const auto off = TrainConfig::fromJson({{"ask_imitation", false}});
  EXPECT_DOUBLE_EQ(off.askImitationGap, 0.0);
  EXPECT_EQ(TrainConfig::fromJson(off.toJson()).toJson(), off.toJson());
  const auto c = TrainConfig::fromJson({{"ask_reward", 0.3}, {"policy", "asa"}, {"ask_imitation_gap", 0}});
  EXPECT_TRUE(c.askImitation);
  EXPECT_DOUBLE_EQ(c.askImitationGap, 0.0);
  EXPECT_DOUBLE_EQ(c.askReward, 0.3);
  EXPECT_EQ(c.policy, Policy::ASA);
  EXPECT_EQ(TrainConfig::fromJson(c.toJson()).toJson(), c.toJson());
}

TEST(AgentTraining, AgentFileErrorsNameTheFile) {
  const std::string dir = freshDir("agent_badfile");
  const std::string bad = dir + "/bad.pt";
  justask::writeFileAtomic(bad, "not an archive");
  EXPECT_NE(messageOf<FormatError>([&] { agent::loadAgent(bad); }).find(bad), std::string::npos);
  EXPECT_NE(messageOf<IoError>([&] { agent::loadAgent(dir + "/missing.pt"); }).find("missing.pt"), std::string::npos);
}

}  // namespace

namespace {

JUSTASK_DATA_TEST(Speaker, TinySpeakerLearnsItsPathsAndRoundTrips) {
  Fixture f(data, 4);
  train::SpeakerTrainOptions o;
  o.model.hidden = 64;
  o.model.wordEmbedding = 32;
  o.model.dropout = 0;
  o.batchSize = int(f.episodes.size());
  o.learningRate = 1e-2;
  o.iterations = 300;
  o.evalEvery = 100;
  o.threads = 1;
  const std::string out = freshDir(data.name + "_speaker_tiny");
  agent::SpeakerConfig untrainedConfig = o.model;
  untrainedConfig.vocabSize = f.vocab.size();
  untrainedConfig.featureSize = 0;
  agent::Speaker untrained(untrainedConfig);
  const double before = train::speakerBleu(untrained, f.world, f.tasks, f.vocab);
  const auto s = train::trainSpeaker(o, f.world, f.episodes, &f.tasks, f.vocab, out, false);
  EXPECT_EQ(s.iterations, 300);
  EXPECT_LT(before, 0.1);
  EXPECT_GT(s.bestBleu, 0.5);  // it has memorised the instructions of its 4 paths
  auto loaded = agent::loadSpeaker(out + "/best.pt");
  EXPECT_NEAR(train::speakerBleu(loaded.speaker, f.world, f.tasks, f.vocab), s.bestBleu, 1e-9);
  const auto words = train::describePaths(loaded.speaker, f.world, f.tasks, f.vocab);
  ASSERT_EQ(words.size(), f.tasks.tasks().size());
  EXPECT_FALSE(words[0].empty());
  agent::EnvDropModel notASpeaker(f.tinyConfig().model);
  agent::saveAgent(out + "/agent.pt", notASpeaker, {});
  EXPECT_NE(messageOf<FormatError>([&] { agent::loadSpeaker(out + "/agent.pt"); }).find("agent.pt"), std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { agent::SpeakerConfig::fromJson({{"hiden", 64}}); }).find("'hiden'"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { agent::SpeakerConfig::fromJson({{"dropout", 1.5}}); }).find("'dropout'"),
            std::string::npos);
  // A path step that is not a navigable move is refused, naming the path.
  train::SpeakerPath bad{f.episodes[0].scan, {f.episodes[0].path.front(), f.episodes[0].path.back()}, 0.0, "bad-path"};
  if (f.episodes[0].path.size() > 3) {
    EXPECT_NE(messageOf<InvalidArgument>([&] { train::speakerInputs(f.world, {&bad}); }).find("bad-path"), std::string::npos);
  }
}

}  // namespace

namespace {

JUSTASK_DATA_TEST(Exploration, HumanGuidedAgainstPreExplorationRunsAndResumes) {
  Fixture f(data, 6);
  const std::string dir = freshDir(data.name + "_exploration_experiment");
  TrainConfig c = f.tinyConfig();
  c.iterations = 20;
  c.mlWeight = 1;
  c.reinforce = false;
  trainAgent(c, f.data(), dir + "/base", false, "", false);
  train::SpeakerTrainOptions so;
  so.model.hidden = 32;
  so.model.wordEmbedding = 16;
  so.iterations = 3;
  so.threads = 1;
  trainSpeaker(so, f.world, f.episodes, nullptr, f.vocab, dir + "/speaker", false);

  ExplorationOptions o;
  o.sizes = {1, 3, 100000};
  o.methods = {"hge", "hge_il", "pre"};
  o.fineTune = c;
  o.fineTune.iterations = 2;
  ExplorationInputs in;
  in.world = f.world;
  in.vocab = &f.vocab;
  in.baseFile = dir + "/base/last.pt";
  in.asa = agent::loadAgent(dir + "/base/last.pt").model;  // not used: the log below is there
  in.speaker = agent::loadSpeaker(dir + "/speaker/last.pt").speaker;
  const std::string runs = dir + "/runs";
  // T_a explored by a person who was asked once per episode and walked the path: the log is
  // reused as it is, as a person's session would be (the CLI test lets the ASA agent explore).
  const auto [ta, tbExpected] = tasks::splitTasks(f.tasks, tasks::SplitKind::Disjoint, o.seed);
  std::vector<tasks::InteractionRecord> session;
  for (const auto& e : ta.episodes()) {
    const auto& t = ta.task(e);
    tasks::InteractionRecord r;
    r.instrId = e.instrId;
    r.scan = t.scan;
    r.instruction = ta.instruction(e);
    r.policy = "person";
    for (const auto& vp : t.path) r.states.push_back({vp, t.heading, 0.0});
    r.questions.push_back({0, t.path[0], t.heading, t.path[1], 1, ""});
    r.reachedGoal = true;
    session.push_back(r);
  }
  // Given as the person's log (`--log`); a record of an episode outside T_a is refused first.
  const std::string personLog = dir + "/person.jsonl";
  std::vector<tasks::InteractionRecord> wrong = session;
  wrong.back().instrId = tbExpected.episodes().front().instrId;
  tasks::writeInteractionLog(personLog, wrong);
  o.interactionLog = personLog;
  EXPECT_NE(messageOf<FormatError>([&] { explorationExperiment(o, in, f.tasks, runs, false); })
                .find(personLog + ": line " + std::to_string(wrong.size()) + ": episode '" + wrong.back().instrId +
                      "' is not one of T_a's"),
            std::string::npos);
  tasks::writeInteractionLog(personLog, session);
  const auto j = explorationExperiment(o, in, f.tasks, runs, false);

  EXPECT_EQ(j["experiment"], "exploration");
  EXPECT_EQ(j["ta_episodes"].get<size_t>() + j["tb_episodes"].get<size_t>(), f.tasks.episodes().size());
  EXPECT_EQ(j["clamped_sizes"], nlohmann::json::array({100000}));
  const size_t available = j["hge_available"].get<size_t>();
  ASSERT_EQ(available, ta.episodes().size());  // every episode of the session moved and arrived
  EXPECT_EQ(j["exploration"]["questions"], 1.0);
  ASSERT_EQ(j["rows"].size(), 10u);  // base, then 3 methods at sizes 1, 3 and all usable episodes
  EXPECT_EQ(j["rows"][0]["method"], "base");
  EXPECT_EQ(j["rows"][6]["method"], "pre");
  EXPECT_EQ(j["rows"][6]["size"], 3);
  EXPECT_EQ(j["rows"][9]["size"], available);
  EXPECT_EQ(tasks::TaskSet::load(runs + "/hge_" + std::to_string(available) + "/tasks.json").tasks().size(), available);
  EXPECT_EQ(j["rows"][1]["episodes"].get<size_t>(), j["tb_episodes"].get<size_t>());

  // The data: HGE's tasks are the logged paths; the pre-exploration paths are new, in T_b's
  // scans, with the speaker's instructions.
  const auto log = tasks::readInteractionLog(runs + "/exploration.jsonl");
  EXPECT_EQ(log.size(), j["ta_episodes"].get<size_t>());
  const auto hge = tasks::TaskSet::load(runs + "/hge_tasks.json");
  ASSERT_EQ(hge.tasks().size(), ta.episodes().size());
  for (size_t i = 0; i < hge.tasks().size(); ++i) {
    EXPECT_EQ(hge.tasks()[i].path, ta.task(ta.episodes()[i]).path) << i;
    EXPECT_EQ(hge.tasks()[i].instructions.at(0), ta.instruction(ta.episodes()[i])) << i;
  }
  const auto tb = tasks::TaskSet::load(runs + "/Tb.json");
  std::set<std::string> tbScans;
  for (const auto& t : tb.tasks()) tbScans.insert(t.scan);
  const auto pre = tasks::TaskSet::load(runs + "/pre_tasks.json");
  ASSERT_EQ(pre.tasks().size(), available);
  for (const auto& p : pre.tasks()) {
    EXPECT_EQ(tbScans.count(p.scan), 1u) << p.pathId;
    ASSERT_EQ(p.instructions.size(), 1u);
    EXPECT_FALSE(p.instructions[0].empty());
    for (const auto& t : f.tasks.tasks()) {
      EXPECT_FALSE(p.scan == t.scan && p.path.front() == t.path.front() && p.path.back() == t.path.back()) << p.pathId;
    }
  }
  EXPECT_TRUE(nlohmann::json::parse(justask::readFile(runs + "/hge_3/config.json"))["reinforce"].get<bool>());
  EXPECT_FALSE(nlohmann::json::parse(justask::readFile(runs + "/hge_il_3/config.json"))["reinforce"].get<bool>());

  // A rerun reuses the runs folder: no retraining, the same rows.
  const auto stamp = std::filesystem::last_write_time(runs + "/pre_3/last.pt");
  const auto again = explorationExperiment(o, in, f.tasks, runs, false);
  EXPECT_EQ(std::filesystem::last_write_time(runs + "/pre_3/last.pt"), stamp);
  for (size_t i = 0; i < j["rows"].size(); ++i) EXPECT_EQ(again["rows"][i]["sr"], j["rows"][i]["sr"]) << i;

  justask::writeFileAtomic(dir + "/exploration.json", j.dump());
  const std::string html = renderReport(dir, "exploration");
  EXPECT_NE(html.find("Figure 5"), std::string::npos);
  EXPECT_NE(html.find("pre-exploration"), std::string::npos);
  EXPECT_NE(html.find("exploration.json (disjoint split)"), std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { parseExplorationMethods("hge,bt"); }).find("'bt'"), std::string::npos);
}

}  // namespace

namespace {

JUSTASK_DATA_TEST(Speaker, ResumeAfterAStopEqualsAnUninterruptedRun) {
  Fixture f(data, 4);
  train::SpeakerTrainOptions o;
  o.model.hidden = 32;
  o.model.wordEmbedding = 16;
  o.model.dropout = 0.3;  // the torch RNG matters
  o.batchSize = 3;        // batches straddle epochs
  o.learningRate = 1e-2;
  o.iterations = 6;
  o.evalEvery = 3;
  const std::string full = freshDir(data.name + "_speaker_full"), part = freshDir(data.name + "_speaker_part");
  trainSpeaker(o, f.world, f.episodes, &f.tasks, f.vocab, full, false);
  train::SpeakerTrainOptions first = o;
  first.iterations = 3;
  trainSpeaker(first, f.world, f.episodes, &f.tasks, f.vocab, part, false);
  const auto s = trainSpeaker(o, f.world, f.episodes, &f.tasks, f.vocab, part, false, true);
  EXPECT_EQ(s.iterations, 6);
  auto a = agent::loadSpeaker(full + "/last.pt").speaker->named_parameters();
  auto b = agent::loadSpeaker(part + "/last.pt").speaker->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  for (const auto& p : a) EXPECT_LE((p.value() - b[p.key()]).abs().max().item<double>(), 1e-6) << p.key();
  EXPECT_EQ(iterationAndLoss(full + "/log.csv").size(), 7u);
  EXPECT_EQ(iterationAndLoss(full + "/log.csv"), iterationAndLoss(part + "/log.csv"));
  EXPECT_NE(messageOf<IoError>([&] {
              trainSpeaker(o, f.world, f.episodes, &f.tasks, f.vocab, freshDir(data.name + "_speaker_none"), false, true);
            }).find("checkpoint.pt"),
            std::string::npos);
}

}  // namespace
