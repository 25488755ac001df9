#include "justask/tasks/baselines.h"

#include <algorithm>
#include <random>

#include "justask/core/error.h"
#include "justask/navgraph/simulator.h"
#include "justask/navgraph/teacher.h"

namespace justask::tasks {

BaselineAgent parseBaselineAgent(const std::string& name) {
  if (name == "shortest") return BaselineAgent::Shortest;
  if (name == "random") return BaselineAgent::Random;
  if (name == "stop") return BaselineAgent::Stop;
  throw InvalidArgument("unknown baseline agent '" + name + "' (expected shortest, random or stop)");
}

namespace {

constexpr int kRandomMaxActions = 30;  // R2R's random agent acts for 30 steps
constexpr int kRandomMoves = 5;
constexpr int kShortestMaxActions = 300;  // safety net; shortest paths need far fewer

TrajectoryPoint pointOf(const navgraph::SimState& s) { return {s.location->id, s.heading, s.elevation}; }

}  // namespace

std::vector<Trajectory> runBaseline(BaselineAgent agent, std::shared_ptr<const navgraph::NavGraphSet> graphs,
                                    const TaskSet& tasks, uint64_t seed, int batchSize) {
  const auto& episodes = tasks.episodes();
  std::vector<Trajectory> out;
  out.reserve(episodes.size());
  if (agent == BaselineAgent::Shortest) {
    for (const auto& e : episodes) {
      if (!tasks.task(e).hasGoal()) {
        throw InvalidArgument("episode " + e.instrId + " has no goal: the shortest agent needs one");
      }
    }
  }
  std::mt19937_64 rng(seed);
  for (size_t begin = 0; begin < episodes.size(); begin += size_t(batchSize)) {
    const size_t n = std::min(size_t(batchSize), episodes.size() - begin);
    navgraph::SimulatorConfig cfg;
    cfg.discretized = true;
    cfg.batchSize = int(n);
    navgraph::Simulator sim(graphs, cfg);
    std::vector<std::string> scans, vps;
    std::vector<double> headings, elevations(n, 0.0);
    std::vector<int> goals(n, -1);
    for (size_t i = 0; i < n; ++i) {
      const R2RTask& t = tasks.task(episodes[begin + i]);
      scans.push_back(t.scan);
      vps.push_back(t.path.front());
      headings.push_back(t.heading);
      if (t.hasGoal()) goals[i] = graphs->get(t.scan).index(t.path.back());
    }
    sim.newEpisode(scans, vps, headings, elevations);
    std::vector<Trajectory> batch(n);
    for (size_t i = 0; i < n; ++i) {
      batch[i].instrId = episodes[begin + i].instrId;
      batch[i].path.push_back(pointOf(sim.getState()[i]));
    }
    if (agent == BaselineAgent::Shortest) {
      std::vector<bool> ended(n, false);
      for (int step = 0; step < kShortestMaxActions; ++step) {
        std::vector<int> idx(n, 0);
        std::vector<double> dh(n, 0.0), de(n, 0.0);
        bool any = false;
        for (size_t i = 0; i < n; ++i) {
          if (ended[i]) continue;
          const navgraph::LowLevelAction a = navgraph::shortestPathAction(sim.getState()[i], goals[i]);
          if (a.isStop()) {
            ended[i] = true;
            continue;
          }
          any = true;
          idx[i] = a.index;
          dh[i] = a.heading;
          de[i] = a.elevation;
        }
        if (!any) break;
        sim.makeAction(idx, dh, de);
        for (size_t i = 0; i < n; ++i) {
          if (!ended[i]) batch[i].path.push_back(pointOf(sim.getState()[i]));
        }
      }
    } else if (agent == BaselineAgent::Random) {
      // Turn right 0..11 times (a random heading), then go to the most central navigable
      // location up to five times, turning right while nothing is navigable.
      std::uniform_int_distribution<int> turns(-11, 0);
      std::vector<int> counter(n);
      for (auto& c : counter) c = turns(rng);
      std::vector<bool> ended(n, false);
      for (int step = 0; step < kRandomMaxActions; ++step) {
        std::vector<int> idx(n, 0);
        std::vector<double> dh(n, 0.0), de(n, 0.0);
        for (size_t i = 0; i < n; ++i) {
          if (counter[i] >= kRandomMoves) {
            ended[i] = true;
          } else if (counter[i] < 0) {
            dh[i] = 1;
            counter[i] += 1;
          } else if (sim.getState()[i].navigableLocations.size() > 1) {
            idx[i] = 1;
            counter[i] += 1;
          } else {
            dh[i] = 1;
          }
        }
        sim.makeAction(idx, dh, de);
        for (size_t i = 0; i < n; ++i) {
          if (!ended[i]) batch[i].path.push_back(pointOf(sim.getState()[i]));
        }
      }
    }
    for (auto& t : batch) out.push_back(std::move(t));
  }
  return out;
}

}  // namespace justask::tasks
