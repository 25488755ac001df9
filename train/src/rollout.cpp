#include "justask/train/rollout.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "justask/agent/angle_features.h"
#include "justask/agent/fixed_context_attention.h"
#include "justask/core/error.h"
#include "justask/navgraph/camera.h"

namespace justask::train {

using agent::EnvEpisode;
using agent::kAngleFeatureSize;
using navgraph::CandidateList;
using navgraph::NavGraph;

Policy parsePolicy(const std::string& name) {
  if (name == "base") return Policy::Base;
  if (name == "mc") return Policy::MC;
  if (name == "asa") return Policy::ASA;
  throw InvalidArgument("unknown policy '" + name + "' (expected base, mc or asa)");
}

std::string policyName(Policy p) {
  switch (p) {
    case Policy::Base: return "base";
    case Policy::MC: return "mc";
    case Policy::ASA: return "asa";
  }
  return "?";
}

namespace {

struct EpState {
  int vp = 0;
  int headingIndex = 0;
  int elevationIndex = 1;  // 0: -30, 1: 0, 2: +30 degrees
  bool ended = false;
  bool stopped = false;  // ended by choosing STOP
  int questions = 0;
  int actions = 0;
  int forced = -1;  // candidate index the next step must execute (after an ASA question)
  bool misled = false;  // an answer in this episode was wrong (ASA imitation: ask from then on)
};

// The ground-truth viewpoint nearest `vp`.
int nearestOnPath(const NavGraph& g, const std::vector<int>& path, int vp) {
  int best = path.front();
  double bd = std::numeric_limits<double>::infinity();
  for (int p : path) {
    const double d = g.distance(vp, p);
    if (d < bd) bd = d, best = p;
  }
  return best;
}

// ASA imitation: whether action `a` (a candidate index, or n = STOP) is as good as `best`, the
// teacher's action: the same action, STOP within the success distance, or a move that ends as
// near the goal as the best move does (another shortest path).
bool asGoodAs(const NavGraph& g, int vp, int goal, const navgraph::CandidateList& cl, int a, int best,
              double successDistance) {
  const int n = int(cl.size());
  if (a == best) return true;
  if (a == n) return g.distance(vp, goal) < successDistance;
  if (best == n) return false;
  return g.distance(cl[size_t(a)].viewpoint->index, goal) <= g.distance(cl[size_t(best)].viewpoint->index, goal) + 1e-6;
}

// The top-two gap of probabilities p[0..count) (MC's confusion): p_sorted[0] - p_sorted[1].
template <class T>
T topTwoGap(const T* p, int count) {
  T p0 = -1, p1 = -1;
  for (int k = 0; k < count; ++k) {
    if (p[k] > p0) p1 = p0, p0 = p[k];
    else if (p[k] > p1) p1 = p[k];
  }
  return p0 - p1;
}

// ASA imitation labels of one step, at each row where asking is offered (from the step's
// detached logits over the moves and STOP): with `gap` > 0, whether the agent is confused (its
// top-two gap below `gap`); with 0, whether its own greedy action is not as good as `best`.
// Once a wrong answer has been followed (`misled`, only under answer noise), every step is
// labelled ask: the agent has been led off its instruction, and only the oracle knows the way
// back (an agent trained under noise learns to ask again where it suspects a wrong answer).
struct AskLabels {
  std::vector<int64_t> rows, cols;
  std::vector<float> labels;  ///< 1: ask
  double gap = 0;  ///< > 0: label by the model's confusion instead (RolloutOptions::askImitationGap)

  bool add(const float* logitsRow, int r, int askCol, const NavGraph& g, int vp, int goal,
           const navgraph::CandidateList& cl, int best, double successDistance, bool misled) {
    const int n = int(cl.size()) + 1;  // the moves and STOP; `ask` left out
    bool ask;
    if (misled) {
      ask = true;
    } else if (gap > 0) {
      const float top = *std::max_element(logitsRow, logitsRow + n);
      std::vector<double> p(static_cast<size_t>(n));
      double z = 0;
      for (int k = 0; k < n; ++k) z += (p[size_t(k)] = std::exp(double(logitsRow[k] - top)));
      for (double& v : p) v /= z;
      ask = n >= 2 && topTwoGap(p.data(), n) < gap;
    } else {
      const int own = int(std::max_element(logitsRow, logitsRow + n) - logitsRow);
      ask = !asGoodAs(g, vp, goal, cl, own, best, successDistance);
    }
    rows.push_back(r);
    cols.push_back(askCol);
    labels.push_back(ask ? 1.0f : 0.0f);
    return ask;
  }

  // The summed binary cross entropy of p(ask) (`logp`: log-softmax over all actions) against
  // `labels`.
  torch::Tensor crossEntropy(const torch::Tensor& logp) {
    if (rows.empty()) return torch::zeros({});
    auto lpAsk = logp.index({torch::tensor(rows), torch::tensor(cols)});
    auto y = torch::from_blob(labels.data(), {int64_t(labels.size())}).clone();
    auto lpNot = torch::log1p(-lpAsk.exp().clamp_max(1.0 - 1e-6));
    return -(y * lpAsk + (1 - y) * lpNot).sum();
  }
};

}  // namespace

agent::EncodedInstructions encodeBatch(agent::EnvDropModel& model, const std::vector<const EnvEpisode*>& batch) {
  const int B = int(batch.size());
  if (B == 0) throw InvalidArgument("rollout: empty batch");
  int maxLen = 1;
  for (const auto* e : batch) maxLen = std::max(maxLen, e->length);
  auto tokens = torch::zeros({B, maxLen}, torch::kInt64);
  auto lengths = torch::empty({B}, torch::kInt64);
  int64_t* tp = tokens.data_ptr<int64_t>();
  int64_t* lp = lengths.data_ptr<int64_t>();
  for (int i = 0; i < B; ++i) {
    std::copy(batch[size_t(i)]->tokens.begin(), batch[size_t(i)]->tokens.begin() + maxLen, tp + int64_t(i) * maxLen);
    lp[i] = batch[size_t(i)]->length;
  }
  return model->encode(tokens, lengths);
}

void fillViewFeatures(const AgentWorld& world, int scan, int vp, int headingIndex, float* out) {
  const int D = world.imageDim(), A = agent::kAngleFeatureSize, F = D + A;
  const float* img = D > 0 && !world.pixels ? world.features.get(scan, vp) : nullptr;
  const auto& angles = agent::viewAngleFeatures(headingIndex);
  for (int v = 0; v < 36; ++v) {
    if (img) std::copy(img + int64_t(v) * D, img + int64_t(v + 1) * D, out + int64_t(v) * F);
    else std::fill(out + int64_t(v) * F, out + int64_t(v) * F + D, 0.0f);
    std::copy(angles.begin() + v * A, angles.begin() + (v + 1) * A, out + int64_t(v) * F + D);
  }
}

void fillCandidateFeature(const AgentWorld& world, int scan, int vp, const navgraph::CandidateView& c, float* out) {
  const int D = world.imageDim();
  if (D > 0 && !world.pixels) {
    const float* img = world.features.get(scan, vp);
    std::copy(img + int64_t(c.viewIndex) * D, img + int64_t(c.viewIndex + 1) * D, out);
  } else {
    std::fill(out, out + D, 0.0f);
  }
  agent::angleFeature(c.heading, c.elevation, out + D);
}

RolloutResult rollout(agent::EnvDropModel& model, const AgentWorld& world,
                      const std::vector<const EnvEpisode*>& batch, const RolloutOptions& o, std::mt19937_64& rng) {
  const auto enc = encodeBatch(model, batch);
  return rollout(model, world, batch, enc, o, rng);
}

namespace {

// What a policy adds to the agent's own choices: the base agent nothing, MC a question in place
// of a confused choice, the ASA an `ask` action the agent may choose. A new policy or question
// type is one more of these (and a case in makeAskingPolicy).
class AskingPolicy {
 public:
  virtual ~AskingPolicy() = default;
  /// The candidate column of the `ask` action for an episode in state `s` with `n` candidates
  /// (after them and STOP), or -1 where there is none.
  virtual int askColumn(const EpState& /*s*/, int /*n*/) const { return -1; }
  /// Whether asksInstead reads the step's probabilities.
  virtual bool readsProbabilities() const { return false; }
  /// Whether the agent asks instead of taking its own choice, from its probabilities `p` over
  /// the `n` candidates and STOP.
  virtual bool asksInstead(const EpState& /*s*/, const float* /*p*/, int /*n*/) const { return false; }
};

class ModelConfusion : public AskingPolicy {
 public:
  explicit ModelConfusion(const RolloutOptions& o) : epsilon_(o.epsilon), maxQuestions_(o.maxQuestions) {}
  bool readsProbabilities() const override { return true; }
  bool asksInstead(const EpState& s, const float* p, int n) const override {
    return s.questions < maxQuestions_ && n >= 1 && topTwoGap(p, n + 1) < epsilon_;
  }

 private:
  double epsilon_;
  int maxQuestions_;
};

class AskAction : public AskingPolicy {
 public:
  // Teacher forcing offers the ask action only to the ask imitation.
  explicit AskAction(const RolloutOptions& o)
      : offered_(o.feedback != Feedback::Teacher || o.askImitation), maxQuestions_(o.maxQuestions) {}
  int askColumn(const EpState& s, int n) const override {
    return offered_ && s.forced < 0 && s.questions < maxQuestions_ ? n + 1 : -1;
  }

 private:
  bool offered_;
  int maxQuestions_;
};

std::unique_ptr<AskingPolicy> makeAskingPolicy(const RolloutOptions& o) {
  switch (o.policy) {
    case Policy::Base: return std::make_unique<AskingPolicy>();
    case Policy::MC: return std::make_unique<ModelConfusion>(o);
    case Policy::ASA: return std::make_unique<AskAction>(o);
  }
  return std::make_unique<AskingPolicy>();
}

// What the active episodes see at one step, as the decoder takes it: [R, 36] views and [R, K]
// candidates (the moves, STOP as zeros, the ask as ones), read in place from the feature store
// and angle tables, or as tensors end to end (where the CNN's features are added).
struct Observation {
  int K = 1;
  std::vector<const CandidateList*> cands;
  std::vector<int> askIndex;  // per row: the ask's column, -1 where there is none
  bool dense = false;
  torch::Tensor views, candFeat, candAngles, askOnes, candMask, action;
  agent::GatheredContext viewsAt, candsAt;
};

// The losses' per-step records (row-aligned with that step's active rows).
struct StepRecord {
  std::vector<int> rows;
  torch::Tensor logProb, entropy, value;
  std::vector<float> reward, pgMask, shaping;
};

// One batched rollout, step by step: drop the finished episodes, observe, run the decoder,
// teacher targets (and ask labels), the agent's choices, the moves with their questions and
// rewards; at the end the losses.
class Rollout {
 public:
  Rollout(agent::EnvDropModel& model, const AgentWorld& world, const std::vector<const EnvEpisode*>& batch,
          const agent::EncodedInstructions& enc, const RolloutOptions& o, std::mt19937_64& rng)
      : model_(model), world_(world), batch_(batch), o_(o), rng_(rng), policy_(makeAskingPolicy(o)),
        oracle_(o.noise), enc_(enc), state_{enc.h, enc.h, enc.c} {
    B_ = int(batch.size());
    D_ = world.imageDim();
    A_ = model->config().angleSize;
    F_ = D_ + A_;
    teacher_ = o.feedback == Feedback::Teacher;
    sample_ = o.feedback == Feedback::Sample;
    a2c_ = sample_ && o.computeLoss;
    result_.trajectories.resize(static_cast<size_t>(B_));
    st_.resize(static_cast<size_t>(B_));
    for (int i = 0; i < B_; ++i) {
      const EnvEpisode& e = *batch[size_t(i)];
      st_[size_t(i)].vp = e.start();
      st_[size_t(i)].headingIndex = nearestHeadingIndex(e.heading);
      auto& t = result_.trajectories[size_t(i)];
      t.instrId = e.instrId;
      t.path.push_back({world.graphs->at(e.scan).viewpoint(e.start()).id, e.heading, 0.0});
    }
    rows_.resize(static_cast<size_t>(B_));
    std::iota(rows_.begin(), rows_.end(), 0);
    bootstrap_.assign(static_cast<size_t>(B_), 0.0f);
  }

  RolloutResult run() {
    const int hardCap = o_.maxActions + o_.maxQuestions + 1;
    for (int t = 0; t < hardCap && dropFinished(); ++t) {
      Observation obs = observe();
      if (world_.pixels) addCnnFeatures(obs);
      auto [next, logits] = obs.dense ? model_->step(obs.action, obs.views, obs.candFeat, obs.candMask, state_, enc_)
                                      : model_->step(obs.action, obs.viewsAt, obs.candsAt, obs.candMask, state_, enc_);
      state_ = next;
      Step step;
      step.logits = logits;
      teacherTargets(obs, step);
      choose(obs, step);
      act(obs, step);
      if (a2c_) steps_.push_back(std::move(step.rec));
    }
    finishLosses();
    return std::move(result_);
  }

 private:
  // One decoder step's outputs and what the phases derive from them.
  struct Step {
    torch::Tensor logits, logitsDetached, probsMc, valueNow;
    std::vector<int> target, teacherMove, chosen;
    AskLabels askLabels;
    StepRecord rec;
  };

  const EpState& stateOf(int r) const { return st_[size_t(rows_[size_t(r)])]; }
  const EnvEpisode& episodeOf(int r) const { return *batch_[size_t(rows_[size_t(r)])]; }

  // Keeps the unfinished episodes as the decoder's rows; false when none is left.
  bool dropFinished() {
    std::vector<int> active;
    std::vector<int64_t> keep;
    for (size_t r = 0; r < rows_.size(); ++r) {
      if (!st_[size_t(rows_[r])].ended) {
        active.push_back(rows_[r]);
        keep.push_back(int64_t(r));
      }
    }
    if (active.empty()) return false;
    if (active.size() != rows_.size()) {
      auto idx = torch::tensor(keep, torch::kInt64);
      state_.h = state_.h.index_select(0, idx);
      state_.hTilde = state_.hTilde.index_select(0, idx);
      state_.c = state_.c.index_select(0, idx);
      enc_.context = enc_.context.index_select(0, idx);
      enc_.mask = enc_.mask.index_select(0, idx);
      if (enc_.contextRows.defined()) enc_.contextRows = enc_.contextRows.index_select(0, idx);
      rows_ = active;
    }
    return true;
  }

  // The candidates, the ask where the policy offers it, and the features of every active row.
  Observation observe() const {
    const int R = int(rows_.size());
    Observation obs;
    obs.cands.resize(static_cast<size_t>(R));
    obs.askIndex.assign(static_cast<size_t>(R), -1);
    for (int r = 0; r < R; ++r) {
      const auto& s = stateOf(r);
      obs.cands[size_t(r)] = &world_.candidates->get(episodeOf(r).scan, s.vp, s.headingIndex);
      const int n = int(obs.cands[size_t(r)]->size());
      obs.askIndex[size_t(r)] = policy_->askColumn(s, n);
      obs.K = std::max(obs.K, n + 1 + (obs.askIndex[size_t(r)] >= 0 ? 1 : 0));
    }
    const int K = obs.K;
    obs.dense = world_.pixels != nullptr;
    if (obs.dense) {
      obs.views = torch::empty({R, 36, F_});
      obs.candFeat = torch::zeros({R, K, F_});
    } else {
      for (auto [c, n] : {std::pair{&obs.viewsAt, 36}, {&obs.candsAt, K}}) {
        c->B = R;
        c->N = n;
        c->D = D_;
        c->A = A_;
        c->images.assign(size_t(R) * size_t(n), nullptr);
        c->angles.assign(size_t(R) * size_t(n), nullptr);
      }
      obs.candAngles = torch::empty({R * K, A_});
      obs.askOnes = torch::ones({std::max(D_, A_)});  // the ask's image and angle features
      obs.candsAt.owners = {obs.candAngles, obs.askOnes};
    }
    obs.candMask = torch::ones({R, K}, torch::kBool);
    obs.action = torch::empty({R, A_});
    bool* mptr = obs.candMask.data_ptr<bool>();
    float* aptr = obs.action.data_ptr<float>();
    for (int r = 0; r < R; ++r) {
      const auto& s = stateOf(r);
      const auto& cl = *obs.cands[size_t(r)];
      fillRow(obs, r);
      for (size_t k = 0; k < cl.size(); ++k) mptr[int64_t(r) * K + int64_t(k)] = false;
      mptr[int64_t(r) * K + int64_t(cl.size())] = false;  // STOP: zeros
      if (obs.askIndex[size_t(r)] >= 0) mptr[int64_t(r) * K + obs.askIndex[size_t(r)]] = false;  // ask: ones
      agent::angleFeature(s.headingIndex * navgraph::kHeadingIncrement,
                          (s.elevationIndex - 1) * navgraph::kElevationIncrement, aptr + int64_t(r) * A_);
    }
    return obs;
  }

  // Row r's view and candidate features: copied end to end, else pointers into the store.
  void fillRow(Observation& obs, int r) const {
    const auto& s = stateOf(r);
    const EnvEpisode& e = episodeOf(r);
    const auto& cl = *obs.cands[size_t(r)];
    const int ask = obs.askIndex[size_t(r)], K = obs.K;
    if (obs.dense) {
      fillViewFeatures(world_, e.scan, s.vp, s.headingIndex, obs.views.data_ptr<float>() + int64_t(r) * 36 * F_);
      float* crow = obs.candFeat.data_ptr<float>() + int64_t(r) * K * F_;
      for (size_t k = 0; k < cl.size(); ++k) fillCandidateFeature(world_, e.scan, s.vp, cl[k], crow + int64_t(k) * F_);
      if (ask >= 0) std::fill(crow + int64_t(ask) * F_, crow + int64_t(ask + 1) * F_, 1.0f);
      return;
    }
    const float* img = D_ > 0 ? world_.features.get(e.scan, s.vp) : nullptr;
    const float* angles = agent::viewAngleFeatures(s.headingIndex).data();
    for (int v = 0; v < 36; ++v) {
      if (img) obs.viewsAt.images[size_t(r * 36 + v)] = img + int64_t(v) * D_;
      obs.viewsAt.angles[size_t(r * 36 + v)] = angles + v * A_;
    }
    for (size_t k = 0; k < cl.size(); ++k) {
      const size_t i = size_t(r) * size_t(K) + k;
      if (img) obs.candsAt.images[i] = img + int64_t(cl[k].viewIndex) * D_;
      float* angle = obs.candAngles.data_ptr<float>() + int64_t(i) * A_;
      agent::angleFeature(cl[k].heading, cl[k].elevation, angle);
      obs.candsAt.angles[i] = angle;
    }
    if (ask >= 0) {
      obs.candsAt.images[size_t(r * K + ask)] = D_ > 0 ? obs.askOnes.data_ptr<float>() : nullptr;
      obs.candsAt.angles[size_t(r * K + ask)] = obs.askOnes.data_ptr<float>();
    }
  }

  // End to end: the CNN's features of the 36 views, into the views and the candidates.
  void addCnnFeatures(Observation& obs) const {
    const int R = int(rows_.size()), K = obs.K;
    std::vector<std::pair<int, int>> where(static_cast<size_t>(R));
    std::vector<int64_t> viewIdx(size_t(R) * size_t(K), 0);
    std::vector<float> isView(size_t(R) * size_t(K), 0.0f);
    for (int r = 0; r < R; ++r) {
      where[size_t(r)] = {episodeOf(r).scan, stateOf(r).vp};
      const auto& cl = *obs.cands[size_t(r)];
      for (size_t k = 0; k < cl.size(); ++k) {
        viewIdx[size_t(r) * size_t(K) + k] = cl[k].viewIndex;
        isView[size_t(r) * size_t(K) + k] = 1.0f;
      }
    }
    const torch::Tensor img = world_.pixels->features(where);  // [R, 36, D]
    obs.views = obs.views + torch::constant_pad_nd(img, {0, A_});
    const auto idx = torch::from_blob(viewIdx.data(), {R, K, 1}, torch::kInt64).expand({R, K, D_}).contiguous();
    // Owned copies: autograd keeps both for the backward pass, after these vectors are gone.
    const auto keepView = torch::from_blob(isView.data(), {R, K, 1}).clone();
    obs.candFeat = obs.candFeat + torch::constant_pad_nd(img.gather(1, idx) * keepView, {0, A_});
  }

  // Teacher targets: the episode's own path (STOP at its end), which for R2R tasks is a
  // shortest path and for augmented tasks the trajectory that was traversed; off the path,
  // the next viewpoint on the shortest path to the goal. With the ASA imitation, the target is
  // the ask where the label says so (AskLabels; the teacher's move is the answer). Then the
  // imitation's loss.
  void teacherTargets(const Observation& obs, Step& step) {
    const int R = int(rows_.size());
    step.target.assign(static_cast<size_t>(R), -100);
    step.teacherMove.assign(static_cast<size_t>(R), -100);
    if (o_.askImitation && (teacher_ || a2c_)) step.logitsDetached = step.logits.detach().contiguous();
    step.askLabels.gap = o_.askImitationGap;
    for (int r = 0; teacher_ && r < R; ++r) {
      const auto& s = stateOf(r);
      const EnvEpisode& e = episodeOf(r);
      const auto& cl = *obs.cands[size_t(r)];
      int& tr = step.target[size_t(r)];
      tr = -1;
      const size_t k = size_t(s.actions);
      if (k < e.path.size() && e.path[k] == s.vp) {
        if (k + 1 == e.path.size()) tr = int(cl.size());
        for (size_t c = 0; tr < 0 && c < cl.size(); ++c) {
          if (cl[c].viewpoint->index == e.path[k + 1]) tr = int(c);
        }
      }
      if (tr < 0) tr = agent::Oracle::shortestAction(world_.graphs->at(e.scan), s.vp, e.goal(), cl);
      if (tr < 0) tr = -100;
      step.teacherMove[size_t(r)] = tr;
      const int ask = obs.askIndex[size_t(r)];
      if (tr >= 0 && ask >= 0 &&
          step.askLabels.add(step.logitsDetached.data_ptr<float>() + int64_t(r) * obs.K, r, ask,
                             world_.graphs->at(e.scan), s.vp, e.goal(), cl, tr, o_.successDistance, s.misled)) {
        tr = ask;
      }
    }
    if (!(teacher_ && o_.computeLoss)) return;
    // Cross entropy of the teacher's move among the moves and STOP (`ask` left out), and of
    // the ask decision on its own (ASA imitation).
    const auto& labels = step.askLabels;
    auto tt = torch::from_blob(step.teacherMove.data(), {R}, torch::kInt).to(torch::kInt64);
    const bool asks = !labels.rows.empty();
    const auto moveLogits = asks ? step.logits.index_put({torch::tensor(labels.rows), torch::tensor(labels.cols)},
                                                         torch::full({int64_t(labels.rows.size())}, -1e9f))
                                 : step.logits;
    mlLoss_ = mlLoss_ + torch::nn::functional::cross_entropy(
                            moveLogits, tt,
                            torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-100).reduction(torch::kSum));
    if (asks) mlLoss_ = mlLoss_ + step.askLabels.crossEntropy(torch::log_softmax(step.logits, 1));
  }

  // The agent's own choices: sampled (with the A2C records and, for the ASA imitation, the
  // ask labels of its own states) or greedy; the teacher's are its targets (act).
  void choose(const Observation& obs, Step& step) {
    const int R = int(rows_.size());
    step.chosen.assign(static_cast<size_t>(R), 0);
    if (sample_) {
      auto logp = torch::log_softmax(step.logits, 1);
      auto probs = logp.exp();
      auto pick = torch::multinomial(probs.detach(), 1).squeeze(1);
      auto pa = pick.accessor<int64_t, 1>();
      for (int r = 0; r < R; ++r) step.chosen[size_t(r)] = int(pa[r]);
      if (a2c_) {
        step.rec.logProb = logp.gather(1, pick.unsqueeze(1)).squeeze(1);
        step.rec.entropy = -(probs * logp.masked_fill(obs.candMask, 0.0)).sum(1);
      }
      if (a2c_ && o_.askImitation) {
        // Where asking is possible: the same labels (AskLabels), the shortest-path action as the
        // best move (binary cross entropy on p(ask)).
        for (int r = 0; r < R; ++r) {
          if (obs.askIndex[size_t(r)] < 0) continue;
          const EnvEpisode& e = episodeOf(r);
          const auto& cl = *obs.cands[size_t(r)];
          const NavGraph& g = world_.graphs->at(e.scan);
          const auto& s = stateOf(r);
          const int best = agent::Oracle::shortestAction(g, s.vp, e.goal(), cl);
          if (best < 0) continue;
          step.askLabels.add(step.logitsDetached.data_ptr<float>() + int64_t(r) * obs.K, r, obs.askIndex[size_t(r)], g,
                             s.vp, e.goal(), cl, best, o_.successDistance, s.misled);
        }
        askImitationLoss_ = askImitationLoss_ + step.askLabels.crossEntropy(logp);
      }
    } else if (!teacher_) {
      auto am = step.logits.argmax(1);
      auto aa = am.accessor<int64_t, 1>();
      for (int r = 0; r < R; ++r) step.chosen[size_t(r)] = int(aa[r]);
    }
    if (policy_->readsProbabilities()) step.probsMc = torch::softmax(step.logits.detach(), 1).contiguous();
    if (a2c_) {
      step.rec.value = model_->value(state_);
      step.valueNow = step.rec.value.detach();
      step.rec.rows = rows_;
      step.rec.reward.assign(size_t(R), 0.0f);
      step.rec.pgMask.assign(size_t(R), 1.0f);
      step.rec.shaping.assign(size_t(R), 0.0f);
    }
  }

  // Each active episode acts: a question (MC in place of its choice; the ASA's ask, whose
  // answer the next step executes) or a move / STOP, with the rewards of A2C.
  void act(const Observation& obs, Step& step) {
    const int R = int(rows_.size());
    for (int r = 0; r < R; ++r) {
      const int i = rows_[size_t(r)];
      auto& s = st_[size_t(i)];
      const EnvEpisode& e = *batch_[size_t(i)];
      const NavGraph& g = world_.graphs->at(e.scan);
      const auto& cl = *obs.cands[size_t(r)];
      const int n = int(cl.size());
      auto& traj = result_.trajectories[size_t(i)];
      bool policyChoice = true;
      int a = step.chosen[size_t(r)];
      if (teacher_) a = step.target[size_t(r)] >= 0 ? step.target[size_t(r)] : noiseless_.answer(g, s.vp, e.goal(), cl, rng_);
      if (s.forced >= 0) {  // the answer to the previous step's question
        a = s.forced;
        s.forced = -1;
        policyChoice = false;
      }
      bool asked = false;
      if (policyChoice && policy_->readsProbabilities() &&
          policy_->asksInstead(s, step.probsMc.data_ptr<float>() + int64_t(r) * step.probsMc.size(1), n)) {
        if (o_.answerer) {
          const int own = std::min(std::max(a, 0), n);
          a = ask(i, s, e, cl, traj, own);
          if (a == kDontKnow) a = own;
        } else {
          a = oracle_.answer(g, s.vp, e.goal(), cl, rng_);
        }
        asked = true;
      }
      if (a2c_ && !policyChoice) step.rec.pgMask[size_t(r)] = 0.0f;
      if (a >= 0 && a == obs.askIndex[size_t(r)]) {
        question(step, r, s, e, g, cl, traj);
        continue;
      }
      if (a > n || a < 0) a = n;  // never execute a padded index
      if (asked) {
        ++s.questions;
        ++result_.questions;
        traj.asks.push_back({int(traj.path.size()) - 1, g.viewpoint(s.vp).id, a < n ? cl[size_t(a)].id() : g.viewpoint(s.vp).id});
      }
      move(step, r, i, a, s, e, g, cl, traj, policyChoice);
    }
  }

  // The ASA's question: the state is kept; the next step executes the answer (while imitating,
  // the teacher's move, as noisy as the oracle: the imitation then shows the way back from
  // where a wrong answer leads).
  void question(Step& step, int r, EpState& s, const EnvEpisode& e, const NavGraph& g, const CandidateList& cl,
                tasks::Trajectory& traj) {
    const int n = int(cl.size());
    if (o_.answerer && !teacher_) {
      // The agent's own best move or STOP (the ask column left out), for "I don't know".
      const torch::Tensor logits = step.logits.detach().contiguous();
      const float* lg = logits.data_ptr<float>() + int64_t(r) * logits.size(1);
      const int own = int(std::max_element(lg, lg + n + 1) - lg);
      const int answer = ask(rows_[size_t(r)], s, e, cl, traj, own);
      s.forced = answer == kDontKnow ? own : answer;
    } else {
      const int right = teacher_ ? step.teacherMove[size_t(r)] : noiseless_.answer(g, s.vp, e.goal(), cl, rng_);
      s.forced = oracle_.corrupt(right, cl, rng_);
      if (s.forced != right) s.misled = true;
    }
    ++s.questions;
    ++result_.questions;
    traj.asks.push_back({int(traj.path.size()) - 1, g.viewpoint(s.vp).id,
                         s.forced < n ? cl[size_t(s.forced)].id() : g.viewpoint(s.vp).id});
    if (a2c_) {
      step.rec.reward[size_t(r)] = float(-o_.askReward);
      if (o_.shaping) step.rec.shaping[size_t(r)] = float(-g.distance(s.vp, nearestOnPath(g, e.path, s.vp)));
    }
  }

  // The answerer's answer to episode i's question (a candidate, n = STOP, or kDontKnow),
  // checked; `own` is the agent's own choice.
  int ask(int i, const EpState& s, const EnvEpisode& e, const CandidateList& cl, const tasks::Trajectory& traj,
          int own) const {
    Question q;
    q.episode = i;
    q.number = s.questions;
    q.scan = e.scan;
    q.vp = s.vp;
    q.headingIndex = s.headingIndex;
    q.elevationIndex = s.elevationIndex;
    q.candidates = &cl;
    q.agentChoice = own;
    q.trajectory = &traj;
    const int a = o_.answerer(q);
    if (a != kDontKnow && (a < 0 || a > int(cl.size()))) {
      throw InvalidArgument("answer " + std::to_string(a) + " is not an action of the question (0.." +
                            std::to_string(cl.size()) + " or kDontKnow)");
    }
    return a;
  }

  // Action `a` (a candidate, or n = STOP) of row r (episode i), and its reward.
  void move(Step& step, int r, int i, int a, EpState& s, const EnvEpisode& e, const NavGraph& g,
            const CandidateList& cl, tasks::Trajectory& traj, bool policyChoice) {
    const int n = int(cl.size());
    const double distBefore = g.distance(s.vp, e.goal());
    ++s.actions;
    float reward = 0, shaping = 0;
    if (a == n) {
      s.ended = true;
      s.stopped = true;
      reward = distBefore < o_.successDistance ? 2.0f : -2.0f;
    } else {
      const int from = s.vp;
      const auto& c = cl[size_t(a)];
      s.vp = c.viewpoint->index;
      s.headingIndex = c.viewIndex % navgraph::kHeadingCount;
      s.elevationIndex = c.viewIndex / navgraph::kHeadingCount;
      traj.path.push_back({c.id(), s.headingIndex * navgraph::kHeadingIncrement,
                           (s.elevationIndex - 1) * navgraph::kElevationIncrement});
      const double distAfter = g.distance(s.vp, e.goal());
      // A move that executes the oracle's answer earns no progress reward: the oracle made
      // it (the question's value shows in what follows). STOP's terminal reward stays.
      reward = !policyChoice ? 0.0f : distAfter < distBefore ? 1.0f : (distAfter > distBefore ? -1.0f : 0.0f);
      if (o_.shaping) shaping = float((distBefore - distAfter) - g.distance(s.vp, nearestOnPath(g, e.path, from)));
      if (s.actions >= o_.maxActions) {  // out of actions: bootstrapped with the critic (EnvDrop)
        s.ended = true;
        if (a2c_) bootstrap_[size_t(i)] = step.valueNow[r].item<float>();
      }
    }
    if (a2c_) {
      step.rec.reward[size_t(r)] = reward;
      step.rec.shaping[size_t(r)] = shaping;
    }
  }

  // The imitation's loss (Teacher) or the A2C loss over the recorded steps (Sample).
  void finishLosses() {
    if (teacher_ && o_.computeLoss) {
      result_.loss = mlLoss_ / double(B_);
      result_.mlLoss = result_.loss.item<double>();
    }
    if (!a2c_ || steps_.empty()) return;
    std::vector<float> ret = bootstrap_;  // discounted return per episode, built backwards
    torch::Tensor pg = torch::zeros({}), critic = torch::zeros({}), ent = torch::zeros({});
    double total = 0, rewardSum = 0;
    for (int t = int(steps_.size()) - 1; t >= 0; --t) {
      const auto& rec = steps_[size_t(t)];
      const int R = int(rec.rows.size());
      std::vector<float> tgt(static_cast<size_t>(R));
      for (int r = 0; r < R; ++r) {
        float& g = ret[size_t(rec.rows[size_t(r)])];
        g = g * float(o_.gamma) + rec.reward[size_t(r)];
        tgt[size_t(r)] = g + rec.shaping[size_t(r)];
        rewardSum += rec.reward[size_t(r)];
      }
      total += R;
      auto target = torch::from_blob(tgt.data(), {R}).clone();
      auto pm = torch::from_blob(const_cast<float*>(rec.pgMask.data()), {R}).clone();
      auto adv = target - rec.value.detach();
      pg = pg + (-rec.logProb * adv * pm).sum();
      critic = critic + (target - rec.value).pow(2).sum() * 0.5;
      ent = ent + (rec.entropy * pm).sum();
    }
    total = std::max(total, 1.0);
    result_.loss = (pg + critic - o_.entropyWeight * ent) / total;
    result_.policyLoss = pg.item<double>() / total;
    result_.criticLoss = critic.item<double>() / total;
    result_.entropy = ent.item<double>() / total;
    result_.meanReward = rewardSum / B_;
    if (o_.askImitation) result_.askLoss = askImitationLoss_ / double(B_);
  }

  agent::EnvDropModel& model_;
  const AgentWorld& world_;
  const std::vector<const EnvEpisode*>& batch_;
  const RolloutOptions& o_;
  std::mt19937_64& rng_;
  const std::unique_ptr<AskingPolicy> policy_;
  const agent::Oracle oracle_;
  const agent::Oracle noiseless_;  // the right answers (which `oracle_` may corrupt)
  int B_ = 0, D_ = 0, A_ = 0, F_ = 0;
  bool teacher_ = false, sample_ = false, a2c_ = false;
  RolloutResult result_;
  std::vector<EpState> st_;
  std::vector<int> rows_;  // the active episodes: rows of the compacted decoder batch
  agent::EncodedInstructions enc_;
  agent::DecoderState state_;
  std::vector<StepRecord> steps_;
  std::vector<float> bootstrap_;
  torch::Tensor mlLoss_ = torch::zeros({});
  torch::Tensor askImitationLoss_ = torch::zeros({});
};

}  // namespace

RolloutResult rollout(agent::EnvDropModel& model, const AgentWorld& world,
                      const std::vector<const EnvEpisode*>& batch, const agent::EncodedInstructions& enc,
                      const RolloutOptions& o, std::mt19937_64& rng) {
  if (batch.empty()) throw InvalidArgument("rollout: empty batch");
  const int D = world.imageDim();
  if (model->config().angleSize != kAngleFeatureSize) throw InvalidArgument("rollout: angle_size must be 128");
  if (model->config().featureSize != D) {
    throw InvalidArgument("rollout: the model expects features of size " + std::to_string(model->config().featureSize) +
                          " but " + (world.pixels ? "the CNN" : "the feature store") + " gives " + std::to_string(D));
  }
  return Rollout(model, world, batch, enc, o, rng).run();
}

}  // namespace justask::train
