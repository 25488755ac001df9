#include "justask/navgraph/simulator.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "sim_fixtures.h"
#include "test_util.h"

namespace justask::navgraph {
namespace {

constexpr double kDeg = kPi / 180.0;

std::shared_ptr<const NavGraphSet> setOf(std::vector<std::shared_ptr<const NavGraph>> graphs) {
  auto set = std::make_shared<NavGraphSet>();
  for (auto& g : graphs) set->add(g);
  return set;
}

Simulator makeSim(std::shared_ptr<const NavGraphSet> set, bool discrete, int batch = 1) {
  SimulatorConfig cfg;
  cfg.discretized = discrete;
  cfg.batchSize = batch;
  return Simulator(std::move(set), cfg);
}

std::vector<std::string> ids(const SimState& s) {
  std::vector<std::string> out;
  for (const auto& n : s.navigableLocations) out.push_back(n.id());
  return out;
}

std::string messageOf(const std::function<void()>& f) { return justask::testing::messageOf<Error>(f); }

TEST(Simulator, DiscretizedViewIndexSequence) {
  auto sim = makeSim(fixtures::lineSet(), true);
  sim.newEpisode({"line"}, {"b"}, {0.0}, {0.0});
  const SimState& s = sim.getState()[0];
  EXPECT_EQ(s.viewIndex, 12);
  EXPECT_EQ(s.step, 0);
  // Twelve right turns go round the horizon and back to view 12.
  for (int k = 1; k <= 12; ++k) {
    sim.makeAction(0, 0, 1.0, 0.0);
    EXPECT_EQ(s.viewIndex, 12 + k % 12) << k;
    EXPECT_NEAR(s.heading, (k % 12) * 30 * kDeg, 1e-12) << k;
    EXPECT_EQ(s.step, k);
  }
  // Any negative change is one step left: 12 -> 23 (330 degrees).
  sim.makeAction(0, 0, -0.01, 0.0);
  EXPECT_EQ(s.viewIndex, 23);
  EXPECT_NEAR(s.heading, 330 * kDeg, 1e-12);
  // Up saturates at +30, down at -30.
  sim.makeAction(0, 0, 0.0, 5.0);
  EXPECT_EQ(s.viewIndex, 35);
  EXPECT_NEAR(s.elevation, 30 * kDeg, 1e-12);
  sim.makeAction(0, 0, 0.0, 1.0);
  EXPECT_EQ(s.viewIndex, 35);
  sim.makeAction(0, 0, 0.0, -1.0);
  EXPECT_EQ(s.viewIndex, 23);
  sim.makeAction(0, 0, 0.0, -1.0);
  EXPECT_EQ(s.viewIndex, 11);
  EXPECT_NEAR(s.elevation, -30 * kDeg, 1e-12);
  sim.makeAction(0, 0, 0.0, -1.0);
  EXPECT_EQ(s.viewIndex, 11);
  // Heading and elevation together.
  sim.makeAction(0, 0, 1.0, 1.0);
  EXPECT_EQ(s.viewIndex, 12);
  EXPECT_EQ(s.step, 19);
}

TEST(Simulator, DiscretizedNewEpisodeSnaps) {
  auto sim = makeSim(fixtures::lineSet(), true);
  struct Case {
    double heading, elevation, wantHeading;
    int wantView;
  };
  const Case cases[] = {
      {0.27, 0.0, 30 * kDeg, 13},        // 15.5 degrees rounds up
      {0.26, 0.0, 0.0, 12},              // 14.9 degrees rounds down
      {6.2, 0.0, 0.0, 12},               // 355 degrees snaps to 0, not 360
      {-0.6, 0.0, 330 * kDeg, 23},       // negative headings wrap first
      {2 * kPi + 1.0, 0.0, 60 * kDeg, 14},
      {0.0, 0.27, 0.0, 24},              // above +15 degrees: looking up
      {0.0, -0.27, 0.0, 0},              // below -15 degrees: looking down
      {0.0, 0.26, 0.0, 12},
      {0.0, 1.5, 0.0, 24},               // limits do not apply in discretized mode
  };
  for (const auto& c : cases) {
    sim.newEpisode({"line"}, {"a"}, {c.heading}, {c.elevation});
    EXPECT_NEAR(sim.getState()[0].heading, c.wantHeading, 1e-12) << c.heading << " " << c.elevation;
    EXPECT_EQ(sim.getState()[0].viewIndex, c.wantView) << c.heading << " " << c.elevation;
  }
}

TEST(Simulator, ContinuousWrapsAndClamps) {
  auto sim = makeSim(fixtures::lineSet(), false);
  sim.newEpisode({"line"}, {"a"}, {-0.5}, {2.0});
  const SimState& s = sim.getState()[0];
  EXPECT_NEAR(s.heading, 2 * kPi - 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(s.elevation, 0.94);
  EXPECT_EQ(s.viewIndex, 0);
  sim.makeAction(0, 0, 7.0, -0.5);
  EXPECT_NEAR(s.heading, std::fmod(2 * kPi - 0.5 + 7.0, 2 * kPi), 1e-12);
  EXPECT_DOUBLE_EQ(s.elevation, 0.44);
  sim.makeAction(0, 0, 0.123, -3.0);
  EXPECT_DOUBLE_EQ(s.elevation, -0.94);
  EXPECT_EQ(s.viewIndex, 0);
  EXPECT_EQ(s.step, 2);
}

TEST(Simulator, NavigableFieldOfViewAndMoves) {
  auto sim = makeSim(fixtures::lineSet(), true);
  // At b looking +y: c straight ahead; a behind and d at 90 degrees are outside +-40.
  sim.newEpisode({"line"}, {"b"}, {0.0}, {0.0});
  const SimState& s = sim.getState()[0];
  EXPECT_EQ(ids(s), (std::vector<std::string>{"b", "c"}));
  EXPECT_DOUBLE_EQ(s.navigableLocations[0].relDistance, 0.0);
  EXPECT_NEAR(s.navigableLocations[1].relHeading, 0.0, 1e-7);
  EXPECT_NEAR(s.navigableLocations[1].relDistance, 2.0, 1e-6);
  // Looking +x (three right turns): d ahead.
  for (int k = 0; k < 3; ++k) sim.makeAction(0, 0, 1.0, 0.0);
  EXPECT_EQ(ids(s), (std::vector<std::string>{"b", "d"}));
  // Moving keeps the heading (plus the requested change): arrive at d still facing +x.
  sim.makeAction(0, 1, 0.0, 0.0);
  EXPECT_EQ(s.location->id, "d");
  EXPECT_NEAR(s.heading, kPi / 2, 1e-12);
  EXPECT_EQ(ids(s), (std::vector<std::string>{"d"}));
  // Excluded viewpoints are never navigable, and not a valid start.
  sim.newEpisode({"line"}, {"a"}, {kPi}, {0.0});
  EXPECT_EQ(ids(s), (std::vector<std::string>{"a"}));
  EXPECT_NE(messageOf([&] { sim.newEpisode({"line"}, {"x"}, {0.0}, {0.0}); }).find("excluded"),
            std::string::npos);
  // Index 0 stays and still counts a step.
  sim.newEpisode({"line"}, {"a"}, {0.0}, {0.0});
  sim.makeAction(0, 0, 0.0, 0.0);
  EXPECT_EQ(s.location->id, "a");
  EXPECT_EQ(s.step, 1);
}

TEST(Simulator, WiderCameraSeesMore) {
  SimulatorConfig cfg;
  cfg.discretized = true;
  cfg.camera.width = 1920;  // vfov 60 * 4 / 2 = 120 degrees half-angle: d (90 degrees) is in
  cfg.camera.height = 480;
  Simulator sim(fixtures::lineSet(), cfg);
  sim.newEpisode({"line"}, {"b"}, {0.0}, {0.0});
  EXPECT_EQ(ids(sim.getState()[0]), (std::vector<std::string>{"b", "c", "d"}));
}

TEST(Simulator, CameraChangesAndUnrestrictedNavigation) {
  SimulatorConfig cfg;
  cfg.discretized = true;
  Simulator sim(fixtures::lineSet(), cfg);
  sim.newEpisode({"line"}, {"b"}, {0.0}, {0.0});
  EXPECT_EQ(ids(sim.getState()[0]), (std::vector<std::string>{"b", "c"}));
  // MatterSim's camera setters act after initialize(): the next state sees the wider camera.
  sim.setCamera({1920, 480, kPi / 3.0});
  sim.makeAction(0, 0, 0.0, 0.0);
  EXPECT_EQ(ids(sim.getState()[0]), (std::vector<std::string>{"b", "c", "d"}));
  EXPECT_THROW(sim.setCamera({0, 480, 1.0}), InvalidArgument);
  EXPECT_THROW(sim.setElevationLimits(0.5, -0.5), InvalidArgument);
  // setRestrictedNavigation(false): every unobstructed included neighbour, behind included.
  cfg.restrictedNavigation = false;
  Simulator all(fixtures::lineSet(), cfg);
  all.newEpisode({"line"}, {"b"}, {0.0}, {0.0});
  std::vector<std::string> got = ids(all.getState()[0]);
  std::sort(got.begin() + 1, got.end());
  EXPECT_EQ(got, (std::vector<std::string>{"b", "a", "c", "d"}));
}

// Checks one state against an independent double-precision reading of the rules: the set of
// navigable viewpoints, the order, and the robot-relative coordinates reconstructing each
// target position.
void checkAgainstRules(const SimState& s, double cosHalf, double tol) {
  const NavGraph& g = *s.graph;
  const Vec3& p = s.location->position;
  std::set<std::string> expected;
  for (const auto& e : g.navigable(s.location->index)) {
    const Vec3& q = g.viewpoint(e.target).position;
    const double dx = q.x() - p.x(), dy = q.y() - p.y();
    const double dot = (dx * std::sin(s.heading) + dy * std::cos(s.heading)) / std::hypot(dx, dy);
    if (std::abs(dot - cosHalf) < 1e-6) return;  // too close to the FOV edge to judge in double
    if (dot >= cosHalf) expected.insert(g.viewpoint(e.target).id);
  }
  const auto& nav = s.navigableLocations;
  ASSERT_FALSE(nav.empty());
  EXPECT_EQ(nav[0].viewpoint, s.location);
  std::set<std::string> got;
  for (size_t k = 1; k < nav.size(); ++k) got.insert(nav[k].id());
  EXPECT_EQ(got, expected);
  for (size_t k = 2; k < nav.size(); ++k) {
    EXPECT_LE(std::hypot(nav[k - 1].relHeading, nav[k - 1].relElevation),
              std::hypot(nav[k].relHeading, nav[k].relElevation));
  }
  for (size_t k = 1; k < nav.size(); ++k) {
    const auto& n = nav[k];
    const double h = s.heading + n.relHeading, e = s.elevation + n.relElevation;
    const Vec3 r{p.x() + n.relDistance * std::cos(e) * std::sin(h),
                 p.y() + n.relDistance * std::cos(e) * std::cos(h), p.z() + n.relDistance * std::sin(e)};
    const Vec3& q = n.viewpoint->position;
    EXPECT_NEAR(r.x(), q.x(), tol);
    EXPECT_NEAR(r.y(), q.y(), tol);
    EXPECT_NEAR(r.z(), q.z(), tol);
    EXPECT_LE(std::abs(n.relHeading), std::acos(cosHalf) + 1e-6);
  }
}

TEST(Simulator, RelativeCoordinatesReconstructTargets) {
  std::vector<std::shared_ptr<const NavGraph>> graphs;
  for (int i = 0; i < 20; ++i) graphs.push_back(fixtures::randomStar("star" + std::to_string(i), 100 + i, 10));
  auto set = setOf(graphs);
  auto sim = makeSim(set, false);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> h(0, 2 * kPi), e(-0.9, 0.9);
  for (int trial = 0; trial < 500; ++trial) {
    sim.newEpisode({"star" + std::to_string(trial % 20)}, {"o"}, {h(rng)}, {e(rng)});
    checkAgainstRules(sim.getState()[0], CameraConfig{}.cosHalfHfov(), 1e-5);
  }
}

TEST(Simulator, BadInputGivesClearErrors) {
  auto sim = makeSim(fixtures::lineSet(), true);
  EXPECT_EQ(messageOf([&] { sim.makeAction(0, 0, 0, 0); }), "makeAction called before newEpisode");
  sim.newEpisode({"line"}, {"b"}, {0.0}, {0.0});
  EXPECT_EQ(messageOf([&] { sim.makeAction(0, 2, 0, 0); }),
            "makeAction batch item 0: navigable index 2 out of range [0, 2) at viewpoint 'b' in scan 'line'");
  EXPECT_EQ(messageOf([&] { sim.makeAction({-1}, {0.0}, {0.0}); }),
            "makeAction batch item 0: navigable index -1 out of range [0, 2) at viewpoint 'b' in scan 'line'");
  EXPECT_EQ(messageOf([&] { sim.makeAction({0, 0}, {0.0, 0.0}, {0.0, 0.0}); }),
            "makeAction indices: expected 1 entries (the batch size), got 2");
  EXPECT_EQ(messageOf([&] { sim.newEpisode({"line"}, {"zz"}, {0.0}, {0.0}); }),
            "unknown viewpoint 'zz' in scan 'line'");
  EXPECT_NE(messageOf([&] { sim.newEpisode({"nope"}, {"a"}, {0.0}, {0.0}); }).find("unknown scan 'nope'"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { sim.newEpisode({"line"}, {"a"}, {NAN}, {0.0}); }).find("finite"), std::string::npos);
  // A failed call changes nothing.
  EXPECT_EQ(sim.getState()[0].location->id, "b");
  EXPECT_EQ(sim.getState()[0].step, 0);
  SimulatorConfig bad;
  bad.camera.vfov = 0;
  EXPECT_NE(messageOf([&] { Simulator(fixtures::lineSet(), bad); }).find("vfov"), std::string::npos);
  bad = {};
  bad.camera.width = -3;
  EXPECT_NE(messageOf([&] { Simulator(fixtures::lineSet(), bad); }).find("-3x480"), std::string::npos);
}

TEST(Simulator, BatchesAreIndependentAndRandomEpisodesAreSeeded) {
  auto set = setOf({fixtures::line(), fixtures::line("line2")});
  auto sim = makeSim(set, true, 2);
  sim.newEpisode({"line", "line2"}, {"b", "a"}, {0.0, 0.0}, {0.0, 0.0});
  sim.makeAction({1, 0}, {0.0, 1.0}, {0.0, 0.0});
  EXPECT_EQ(sim.getState()[0].location->id, "c");
  EXPECT_EQ(sim.getState()[0].viewIndex, 12);
  EXPECT_EQ(sim.getState()[1].location->id, "a");
  EXPECT_EQ(sim.getState()[1].viewIndex, 13);
  EXPECT_EQ(sim.getState()[1].scanId(), "line2");

  auto a = makeSim(set, false, 2), b = makeSim(set, false, 2);
  for (int k = 0; k < 20; ++k) {
    a.newRandomEpisode({"line", "line2"});
    b.newRandomEpisode({"line", "line2"});
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(a.getState()[size_t(i)].location, b.getState()[size_t(i)].location);
      EXPECT_EQ(a.getState()[size_t(i)].heading, b.getState()[size_t(i)].heading);
      EXPECT_TRUE(a.getState()[size_t(i)].location->included);
    }
  }
}

TEST(SimulatorRealData, RandomStatesFollowTheRulesInAllScans) {
  JUSTASK_REQUIRE_SHARED_DATA();
  auto set = std::make_shared<const NavGraphSet>(NavGraphSet::load(justask::testing::connectivityDir()));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> h(0, 2 * kPi), e(-0.6, 0.6);
  for (bool discrete : {true, false}) {
    auto sim = makeSim(set, discrete);
    for (int s = 0; s < set->size(); ++s) {
      const NavGraph& g = set->at(s);
      for (int trial = 0; trial < 20; ++trial) {
        std::uniform_int_distribution<int> pick(0, g.size() - 1);
        int v = pick(rng);
        while (!g.viewpoint(v).included) v = (v + 1) % g.size();
        sim.newEpisode({g.scan()}, {g.viewpoint(v).id}, {h(rng)}, {e(rng)});
        // Positions are single precision, as in MatterSim: reconstruct within a millimetre.
        checkAgainstRules(sim.getState()[0], CameraConfig{}.cosHalfHfov(), 1e-3);
        const auto& nav = sim.getState()[0].navigableLocations;
        std::uniform_int_distribution<int> act(0, int(nav.size()) - 1);
        sim.makeAction(0, act(rng), h(rng) - kPi, 0.0);
        checkAgainstRules(sim.getState()[0], CameraConfig{}.cosHalfHfov(), 1e-3);
      }
    }
  }
}

}  // namespace
}  // namespace justask::navgraph
