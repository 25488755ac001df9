#include "justask/bench/sim_bench.h"
#include "justask/bench/xorshift.h"

#include <algorithm>
#include <memory>
#include <vector>

#include "justask/core/timer.h"
#include "justask/navgraph/candidates.h"
#include "justask/navgraph/simulator.h"

namespace justask::bench {

using namespace justask::navgraph;

namespace {

// Results the compiler must not optimise away.
volatile double gSink = 0;


// makeAction + getState (with the navigable list) per second, per episode.
double stepsPerSecond(const std::shared_ptr<const NavGraphSet>& graphs, int batch, double seconds,
                      uint64_t seed) {
  SimulatorConfig cfg;
  cfg.discretized = true;
  cfg.batchSize = batch;
  cfg.seed = seed;
  Simulator sim(graphs, cfg);
  std::vector<std::string> scans;
  for (int i = 0; i < batch; ++i) scans.push_back(graphs->at(i % graphs->size()).scan());
  sim.newRandomEpisode(scans);
  XorShift rng{seed * 2654435761ull + 1};
  std::vector<int> idx(static_cast<size_t>(batch));
  std::vector<double> dh(static_cast<size_t>(batch)), de(static_cast<size_t>(batch), 0.0);
  size_t steps = 0, checksum = 0;
  Stopwatch clock;
  while (clock.seconds() < seconds) {
    for (int rep = 0; rep < 256; ++rep) {
      const auto& states = sim.getState();
      for (int i = 0; i < batch; ++i) {
        const auto& s = states[size_t(i)];
        checksum += s.navigableLocations.size();
        const uint64_t r = rng.next();
        const size_t nav = s.navigableLocations.size();
        if (nav > 1 && (r & 1)) {
          idx[size_t(i)] = int(1 + (r >> 8) % (nav - 1));
          dh[size_t(i)] = 0;
        } else {
          idx[size_t(i)] = 0;
          dh[size_t(i)] = (r & 2) ? 1.0 : -1.0;
        }
      }
      sim.makeAction(idx, dh, de);
      steps += size_t(batch);
    }
  }
  const double t = clock.seconds();
  gSink = gSink + double(checksum);
  return double(steps) / t;
}

}  // namespace

BenchReport runSimBench(const SimBenchOptions& o) {
  BenchReport report("sim");
  report.setting("graphs", o.graphs);
  report.setting("seed", std::to_string(o.seed));
  report.setting("mode", "discretized, 640x480, vfov 60 deg");

  // Graph loading: best of 3 full loads (parse + validate + index), all cores.
  double best = 1e30;
  std::shared_ptr<const NavGraphSet> graphs;
  for (int r = 0; r < 3; ++r) {
    Stopwatch clock;
    auto loaded = std::make_shared<const NavGraphSet>(NavGraphSet::load(o.graphs));
    best = std::min(best, clock.seconds());
    graphs = loaded;
  }
  size_t vps = 0, edges = 0;
  for (int s = 0; s < graphs->size(); ++s) {
    vps += size_t(graphs->at(s).numIncluded());
    edges += graphs->at(s).edges().size();
  }
  report.setting("scans", std::to_string(graphs->size()) + " (" + std::to_string(vps) +
                              " included viewpoints, " + std::to_string(edges) + " edges)");
  report.add("load all graphs", best * 1000, "ms", "best of 3, parse + validate + index");

  Stopwatch geo;
  for (int s = 0; s < graphs->size(); ++s) gSink = gSink + graphs->at(s).distance(0, 0);
  report.add("geodesics, all scans", geo.seconds() * 1000, "ms",
             "all-pairs shortest paths, computed once per scan");

  report.add("steps/s batch 1", stepsPerSecond(graphs, 1, o.seconds, o.seed), "steps/s",
             "makeAction + getState with navigable list");
  report.add("steps/s batch 64", stepsPerSecond(graphs, 64, o.seconds, o.seed), "steps/s",
             "per episode, one thread");

  // Candidate views: cold = computed (36 views of navigable lists), cached = lookups.
  CandidateIndex index(graphs);
  std::vector<std::pair<int, int>> all;
  for (int s = 0; s < graphs->size(); ++s) {
    for (int v = 0; v < graphs->at(s).size(); ++v) all.emplace_back(s, v);
  }
  size_t touched = 0;
  Stopwatch cold;
  for (const auto& [s, v] : all) touched += index.get(s, v, 0).size();
  const double coldT = cold.seconds();
  report.add("candidate queries/s cold", double(all.size()) / coldT, "queries/s",
             "first query of each viewpoint (all 12 headings computed)");
  XorShift rng{o.seed + 7};
  size_t queries = 0;
  Stopwatch warm;
  while (warm.seconds() < o.seconds) {
    for (int rep = 0; rep < 4096; ++rep) {
      const uint64_t r = rng.next();
      const auto& [s, v] = all[r % all.size()];
      touched += index.get(s, v, int((r >> 32) % kHeadingCount)).size();
      ++queries;
    }
  }
  report.add("candidate queries/s cached", double(queries) / warm.seconds(), "queries/s",
             "random (scan, viewpoint, heading) lookups");
  gSink = gSink + double(touched);
  return report;
}

}  // namespace justask::bench
