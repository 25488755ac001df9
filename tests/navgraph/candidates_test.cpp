#include "justask/navgraph/candidates.h"

#include <cmath>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "justask/navgraph/navigable.h"
#include "sim_fixtures.h"
#include "test_util.h"

namespace justask::navgraph {
namespace {

using fixtures::lineSet;

const CandidateView& byId(const CandidateList& list, const std::string& id) {
  for (const auto& c : list) {
    if (c.id() == id) return c;
  }
  static CandidateView none;
  ADD_FAILURE() << "no candidate " << id;
  return none;
}

TEST(CandidateViews, AssignsEachNeighbourToItsNearestView) {
  CandidateIndex index(lineSet());
  const auto& list = index.get("line", "b", 0);
  ASSERT_EQ(list.size(), 3u);  // a, c, d; never b itself
  // Same height as b, so the horizon views: c ahead (view 12), d at 90 degrees (view 15),
  // a behind (view 18).
  EXPECT_EQ(byId(list, "c").viewIndex, 12);
  EXPECT_EQ(byId(list, "d").viewIndex, 15);
  EXPECT_EQ(byId(list, "a").viewIndex, 18);
  EXPECT_NEAR(byId(list, "c").heading, 0.0, 1e-6);
  EXPECT_NEAR(byId(list, "d").heading, kPi / 2, 1e-6);
  EXPECT_NEAR(std::abs(byId(list, "a").heading), kPi, 1e-6);
  EXPECT_NEAR(byId(list, "d").elevation, 0.0, 1e-9);
  EXPECT_NEAR(byId(list, "d").distance, 3.0, 1e-6);
  // Order: first seen over views 0..35; views 0.. look down, then the horizon from heading 0,
  // and every neighbour is first seen in the look-down ring: c (view 0-1), d (view 2-4), a.
  EXPECT_EQ(list[0].id(), "c");
  EXPECT_EQ(list[1].id(), "d");
  EXPECT_EQ(list[2].id(), "a");
  // Relative to a base heading of 90 degrees.
  const auto& turned = index.get("line", "b", 3);
  EXPECT_NEAR(byId(turned, "d").heading, 0.0, 1e-6);
  EXPECT_NEAR(byId(turned, "c").heading, -kPi / 2, 1e-6);
  EXPECT_EQ(byId(turned, "c").viewIndex, 12);  // views are absolute
}

TEST(CandidateViews, NavigableIndexMatchesTheViewsNavigableList) {
  auto set = std::make_shared<NavGraphSet>();
  for (int i = 0; i < 10; ++i) set->add(fixtures::randomStar("s" + std::to_string(i), 40 + i, 8));
  std::shared_ptr<const NavGraphSet> shared = set;
  CandidateIndex index(shared);
  const CameraConfig cam;
  std::vector<NavigableLocation> nav;
  for (int s = 0; s < shared->size(); ++s) {
    const NavGraph& g = shared->at(s);
    const auto& list = index.get(s, 0, 5);
    // With 80-degree views every 30 degrees, every neighbour is seen from some view.
    EXPECT_EQ(list.size(), g.navigable(0).size());
    for (const auto& c : list) {
      computeNavigable(g, 0, viewHeading(c.viewIndex), viewElevation(c.viewIndex), cam.cosHalfHfov(), nav);
      ASSERT_LT(size_t(c.navigableIndex), nav.size());
      EXPECT_EQ(nav[size_t(c.navigableIndex)].viewpoint, c.viewpoint);
      // No other view has it closer to the centre.
      for (int ix = 0; ix < kViewCount; ++ix) {
        computeNavigable(g, 0, viewHeading(ix), viewElevation(ix), cam.cosHalfHfov(), nav);
        for (size_t j = 1; j < nav.size(); ++j) {
          if (nav[j].viewpoint == c.viewpoint) {
            EXPECT_GE(std::hypot(nav[j].relHeading, nav[j].relElevation), c.centreDistance - 1e-12);
          }
        }
      }
      // Heading relative to base 5 * 30 degrees, and the absolute direction of the target.
      EXPECT_NEAR(c.heading, wrapToPi(c.absHeading - 5 * kHeadingIncrement), 1e-12);
      const Vec3& q = c.viewpoint->position;
      EXPECT_NEAR(std::cos(c.absHeading), q.y() / std::hypot(q.x(), q.y()), 1e-5);
      EXPECT_NEAR(std::sin(c.absHeading), q.x() / std::hypot(q.x(), q.y()), 1e-5);
    }
  }
}

TEST(CandidateViews, CachedQueriesReturnTheSameListAndAreThreadSafe) {
  CandidateIndex index(lineSet());
  const CandidateList* first = &index.get(0, 1, 4);
  EXPECT_EQ(first, &index.get(0, 1, 4));
  const auto fresh = CandidateIndex::compute(index.graphs().at(0), 1, 4, CameraConfig{});
  ASSERT_EQ(fresh.size(), first->size());
  for (size_t i = 0; i < fresh.size(); ++i) {
    EXPECT_EQ(fresh[i].viewpoint, (*first)[i].viewpoint);
    EXPECT_EQ(fresh[i].heading, (*first)[i].heading);
  }
  CandidateIndex shared(lineSet());
  std::vector<std::thread> threads;
  std::vector<const CandidateList*> seen(4);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] { seen[size_t(t)] = &shared.get(0, 0, 2); });
  }
  for (auto& t : threads) t.join();
  for (auto* p : seen) EXPECT_EQ(p, seen[0]);
  EXPECT_THROW(index.get("line", "b", 12), InvalidArgument);
  EXPECT_THROW(index.get("line", "zz", 0), NotFound);
}

TEST(CandidateViewsRealData, EveryNeighbourIsACandidate) {
  JUSTASK_REQUIRE_SHARED_DATA();
  auto set = std::make_shared<const NavGraphSet>(NavGraphSet::load(justask::testing::connectivityDir()));
  CandidateIndex index(set);
  size_t total = 0;
  for (int s = 0; s < set->size(); s += 9) {
    const NavGraph& g = set->at(s);
    for (int v = 0; v < g.size(); ++v) {
      if (!g.viewpoint(v).included) continue;
      std::set<int> want, got;
      for (const auto& e : g.navigable(v)) want.insert(e.target);
      for (const auto& c : index.get(s, v, v % 12)) {
        got.insert(c.viewpoint->index);
        EXPECT_GE(c.viewIndex, 0);
        EXPECT_LT(c.viewIndex, 36);
        EXPECT_LE(std::abs(c.heading), kPi);
      }
      EXPECT_EQ(got, want) << g.scan() << " " << g.viewpoint(v).id;
      total += got.size();
    }
  }
  EXPECT_GT(total, 1000u);
}

}  // namespace
}  // namespace justask::navgraph
