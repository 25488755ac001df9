#pragma once
// One batched rollout of an agent through the navigation graph: teacher forcing (imitation),
// sampling (A2C) or greedy decoding (evaluation), with the Just Ask policies on top: the
// base agent, Model Confusion (MC) and the Action Space Augmentation (ASA) agent.

#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "justask/agent/model.h"
#include "justask/agent/nav_env.h"
#include "justask/agent/pixel_input.h"
#include "justask/navgraph/candidates.h"
#include "justask/tasks/trajectory.h"

namespace justask::train {

enum class Feedback { Teacher, Sample, Argmax };

/// How the agent acts (docs/CONVENTIONS.md, "Just Ask specifics").
enum class Policy {
  Base,  ///< the base agent: never asks
  MC,    ///< asks when p_sorted[0] - p_sorted[1] < epsilon; the oracle's answer is executed
  ASA,   ///< one extra `ask` action (all-ones candidate feature); the next move is the answer
};

Policy parsePolicy(const std::string& name);  ///< "base", "mc", "asa"; InvalidArgument otherwise
std::string policyName(Policy p);

/// The world an agent acts in: graphs, candidate views, image features.
struct AgentWorld {
  std::shared_ptr<const navgraph::NavGraphSet> graphs;
  std::shared_ptr<const navgraph::CandidateIndex> candidates;
  agent::ViewFeatureTable features;  ///< blind when empty (and no pixels)
  /// End to end: the CNN runs on the rendered views inside the rollout (features unused).
  std::shared_ptr<agent::PixelInput> pixels;
  /// D, the image feature size the agent sees: the CNN's with pixels, else the store's.
  int imageDim() const { return pixels ? pixels->dim() : features.dim(); }
};

/// How the agent acts and what its actions earn: the settings a training run (TrainConfig) and
/// one rollout (RolloutOptions) share, declared once. These defaults are a rollout's; a training
/// run's differ where TrainConfig says so.
struct ActingOptions {
  Policy policy = Policy::Base;
  double noise = 0.0;      ///< oracle answer noise C
  int maxActions = 35;     ///< moves + STOP (questions do not count)
  int maxQuestions = 10;   ///< per episode (ASA and MC)
  double askReward = 0.1;  ///< r_ask: the cost of one question (ASA training)
  bool shaping = false;    ///< DIS + DEV in the critic target (ASA training)
  /// ASA imitation of asking. The agent's own greedy action is "wrong" where it is not as good
  /// as the shortest-path action (another move ending as near the goal, or STOP within
  /// successDistance, is as good). Teacher forcing: the cross entropy of the teacher's move
  /// among the moves and STOP (ask left out) plus the binary cross entropy of p(ask) against
  /// "wrong" where asking is possible; the rollout asks at the wrong states and the teacher's
  /// move follows as the answer. Sampling (with computeLoss): `askLoss`, the same binary cross
  /// entropy at every state (its own, possibly off the path) where asking is possible.
  bool askImitation = false;
  /// With askImitation, > 0: "ask" is the label where the model is confused instead, i.e. where
  /// the top-two gap of its probabilities over the moves and STOP is below this (the MC rule
  /// of epsilon = this, learnt as the ask action); 0: where its own move is wrong (above).
  double askImitationGap = 0;
  double gamma = 0.9;          ///< A2C discount
  double entropyWeight = 0.01; ///< A2C entropy bonus
};

/// A question the agent asks of whoever answers (RolloutOptions::answerer): where it stands,
/// what it sees and the moves it may take.
struct Question {
  int episode = 0;   ///< index into the rollout's batch
  int number = 0;    ///< this episode's questions before this one
  int scan = 0;      ///< NavGraphSet index
  int vp = 0;        ///< viewpoint index of the agent
  int headingIndex = 0;    ///< the agent's heading, in 30-degree steps from +y (0..11)
  int elevationIndex = 1;  ///< 0: -30, 1: 0, 2: +30 degrees
  const navgraph::CandidateList* candidates = nullptr;  ///< the moves; action candidates->size() is STOP
  int agentChoice = 0;  ///< the agent's own best move or STOP: what "I don't know" executes
  const tasks::Trajectory* trajectory = nullptr;  ///< the episode so far, start first
};
/// An answerer's "I don't know": the agent goes on with its own choice.
constexpr int kDontKnow = -1;
/// Who answers a question: returns an action (0..n-1 a candidate, n = candidates->size() STOP)
/// or kDontKnow. An answerer may throw to abort the rollout (the exception leaves rollout()).
using Answerer = std::function<int(const Question&)>;

/// One rollout: the acting options and how the agent's actions are chosen.
struct RolloutOptions : ActingOptions {
  Feedback feedback = Feedback::Argmax;
  double epsilon = 0.5;    ///< MC threshold
  double successDistance = 3.0;
  bool computeLoss = false;  ///< build the loss (Teacher: cross entropy; Sample: A2C)
  /// Who answers the agent's questions (MC's and the ASA's): empty = the simulated oracle with
  /// `noise`; else this (a person through the web app), noise unused. Not with Teacher feedback.
  Answerer answerer;
};

struct RolloutResult {
  torch::Tensor loss;  ///< defined with computeLoss: summed CE / batch (Teacher) or the A2C loss (Sample)
  /// Sample with askImitation: the summed binary cross entropy of asking / batch.
  torch::Tensor askLoss;
  double policyLoss = 0, criticLoss = 0, entropy = 0, meanReward = 0, mlLoss = 0;
  int questions = 0;   ///< over the batch
  std::vector<tasks::Trajectory> trajectories;
};

using navgraph::nearestHeadingIndex;
/// The 36 view features [36, D + 128] of `vp` seen with heading index `headingIndex`: the
/// image features (none when blind; zeros with pixels: the rollout adds the CNN's) and the
/// angle features relative to that heading.
void fillViewFeatures(const AgentWorld& world, int scan, int vp, int headingIndex, float* out);
/// The feature [D + 128] of candidate `c` of `vp`: the image feature of its view and its angle.
void fillCandidateFeature(const AgentWorld& world, int scan, int vp, const navgraph::CandidateView& c, float* out);

/// Encodes the instructions of `batch`.
agent::EncodedInstructions encodeBatch(agent::EnvDropModel& model, const std::vector<const agent::EnvEpisode*>& batch);

/// Runs `model` on `batch` from its encoded instructions `enc` (so that the teacher and the
/// sampled rollout of one iteration share one encoding). Finished episodes leave the batch
/// (the decoder runs on the active ones only). The model's mode is the caller's business.
RolloutResult rollout(agent::EnvDropModel& model, const AgentWorld& world,
                      const std::vector<const agent::EnvEpisode*>& batch, const agent::EncodedInstructions& enc,
                      const RolloutOptions& options, std::mt19937_64& rng);
/// The same, encoding the batch first.
RolloutResult rollout(agent::EnvDropModel& model, const AgentWorld& world,
                      const std::vector<const agent::EnvEpisode*>& batch, const RolloutOptions& options,
                      std::mt19937_64& rng);

}  // namespace justask::train
