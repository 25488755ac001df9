#include "justask/navgraph/nav_graph.h"

#include <cmath>
#include <sys/resource.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "test_util.h"

namespace justask::navgraph {
namespace {

// Five viewpoints: a-b-c in a line along +y (2 m apart), d beside b (+x), e excluded.
// b->d is unobstructed only one way; e is unobstructed from a but excluded.
const char* kFive = R"([
 {"image_id":"a","pose":[1,0,0,0, 0,1,0,0, 0,0,1,1.5, 0,0,0,1],"included":true,
  "visible":[false,true,true,true,false],"unobstructed":[false,true,false,false,true],"height":1.5},
 {"image_id":"b","pose":[1,0,0,0, 0,1,0,2, 0,0,1,1.5, 0,0,0,1],"included":true,
  "visible":[true,false,true,true,false],"unobstructed":[true,false,true,true,false],"height":1.5},
 {"image_id":"c","pose":[1,0,0,0, 0,1,0,4, 0,0,1,1.5, 0,0,0,1],"included":true,
  "visible":[true,true,false,false,false],"unobstructed":[false,true,false,false,false],"height":1.5},
 {"image_id":"d","pose":[1,0,0,3, 0,1,0,2, 0,0,1,1.5, 0,0,0,1],"included":true,
  "visible":[true,true,false,false,false],"unobstructed":[false,false,false,false,false],"height":1.5},
 {"image_id":"e","pose":[1,0,0,0.1, 0,1,0,0, 0,0,1,1.5, 0,0,0,1],"included":false,
  "visible":[false,false,false,false,false],"unobstructed":[true,false,false,false,false],"height":1.5}
])";

std::string errorOf(const std::string& text) {
  try {
    NavGraph::parse("five", text, "five_connectivity.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

std::string replaceFirst(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

TEST(NavGraph, ParsesViewpointsAndEdges) {
  auto g = NavGraph::parse("five", kFive, "five.json");
  EXPECT_EQ(g->scan(), "five");
  ASSERT_EQ(g->size(), 5);
  EXPECT_EQ(g->numIncluded(), 4);
  EXPECT_EQ(g->index("c"), 2);
  EXPECT_EQ(g->find("zzz"), -1);
  EXPECT_DOUBLE_EQ(g->viewpoint(3).position.x(), 3.0);
  EXPECT_DOUBLE_EQ(g->viewpoint(3).position.y(), 2.0);
  EXPECT_DOUBLE_EQ(g->viewpoint(3).floorHeight(), 0.0);
  EXPECT_FALSE(g->viewpoint(4).included);
  // Undirected edges between included viewpoints: a-b, b-c, b-d (one-way b->d counts).
  ASSERT_EQ(g->edges().size(), 3u);
  EXPECT_TRUE(g->adjacent(1, 3));
  EXPECT_TRUE(g->adjacent(3, 1));
  EXPECT_FALSE(g->adjacent(0, 4));  // e is excluded
  // Directed navigable transitions follow unobstructed[i][j] and included[j] only.
  EXPECT_EQ(g->navigable(0).size(), 1u);  // a->b (a->e excluded)
  EXPECT_EQ(g->navigable(3).size(), 0u);  // d has no outgoing transitions
  EXPECT_EQ(g->navigable(4).size(), 1u);  // from excluded e to a
  EXPECT_TRUE(g->visible(0, 2));
  EXPECT_THROW(g->index("zzz"), NotFound);
}

TEST(NavGraph, Geodesics) {
  auto g = NavGraph::parse("five", kFive, "five.json");
  EXPECT_DOUBLE_EQ(g->distance(0, 2), 4.0);
  EXPECT_DOUBLE_EQ(g->distance(0, 3), 2.0 + 3.0);
  EXPECT_DOUBLE_EQ(g->distance(2, 2), 0.0);
  EXPECT_TRUE(std::isinf(g->distance(0, 4)));
  EXPECT_EQ(g->shortestPath(0, 3), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(g->shortestPath(3, 0), (std::vector<int>{3, 1, 0}));
  EXPECT_TRUE(g->shortestPath(0, 4).empty());
  EXPECT_EQ(g->nextHop(2, 0), 1);
  EXPECT_EQ(g->nextHop(1, 1), 1);
}

TEST(NavGraph, JsonRoundTrip) {
  auto g = NavGraph::parse("five", kFive, "five.json");
  auto h = NavGraph::parse("five", g->toJson(), "again.json");
  ASSERT_EQ(h->size(), g->size());
  for (int i = 0; i < g->size(); ++i) {
    EXPECT_EQ(h->viewpoint(i).id, g->viewpoint(i).id);
    EXPECT_EQ(h->viewpoint(i).pose, g->viewpoint(i).pose);
    EXPECT_EQ(h->viewpoint(i).included, g->viewpoint(i).included);
    for (int j = 0; j < g->size(); ++j) {
      EXPECT_EQ(h->unobstructed(i, j), g->unobstructed(i, j));
      EXPECT_EQ(h->visible(i, j), g->visible(i, j));
    }
  }
  // The published layout: an array of objects with the six keys.
  auto j = nlohmann::json::parse(g->toJson());
  ASSERT_TRUE(j.is_array());
  for (const char* key : {"image_id", "pose", "included", "visible", "unobstructed", "height"}) {
    EXPECT_TRUE(j[0].contains(key)) << key;
  }
}

TEST(NavGraph, MalformedInputNamesFileIndexAndKey) {
  EXPECT_EQ(errorOf("{}"), "five_connectivity.json: top level: expected an array of viewpoints, got object");
  EXPECT_EQ(errorOf("[]"), "five_connectivity.json: top level: no viewpoints");
  EXPECT_NE(errorOf("[{\"image_id\":").find("five_connectivity.json: byte"), std::string::npos);
  EXPECT_NE(errorOf("[{\"image_id\":").find("malformed JSON"), std::string::npos);
  // Wrong array lengths.
  EXPECT_EQ(errorOf(replaceFirst(kFive, "0,0,1,1.5, 0,0,0,1]", "0,0,1,1.5, 0,0,0]")),
            "five_connectivity.json: viewpoint 0 ('a'): key 'pose': expected 16 numbers (row-major 4x4), got 15");
  EXPECT_EQ(errorOf(replaceFirst(kFive, "\"unobstructed\":[true,false,true,true,false]",
                                 "\"unobstructed\":[true,false,true,true]")),
            "five_connectivity.json: viewpoint 1 ('b'): key 'unobstructed': expected 5 entries (one per viewpoint), got 4");
  EXPECT_EQ(errorOf(replaceFirst(kFive, "\"visible\":[true,true,false,false,false]",
                                 "\"visible\":[true,true,false,false,false,true]")),
            "five_connectivity.json: viewpoint 2 ('c'): key 'visible': expected 5 entries (one per viewpoint), got 6");
  // Wrong types.
  EXPECT_EQ(errorOf(replaceFirst(kFive, "\"image_id\":\"c\"", "\"image_id\":3")),
            "five_connectivity.json: viewpoint 2: key 'image_id': expected a string, got number");
  EXPECT_EQ(errorOf(replaceFirst(kFive, "\"included\":false", "\"included\":0")),
            "five_connectivity.json: viewpoint 4 ('e'): key 'included': expected a boolean, got number");
  EXPECT_EQ(errorOf(replaceFirst(kFive, "\"unobstructed\":[false,true,false,false,false]",
                                 "\"unobstructed\":[false,1,false,false,false]")),
            "five_connectivity.json: viewpoint 2 ('c'): key 'unobstructed' entry 1: expected a boolean, got number");
  EXPECT_EQ(errorOf(replaceFirst(kFive, "[1,0,0,3,", "[1,0,\"x\",3,")),
            "five_connectivity.json: viewpoint 3 ('d'): key 'pose' entry 2: expected a number, got string");
  EXPECT_EQ(errorOf(replaceFirst(kFive, "\"included\":true,", "")),
            "five_connectivity.json: viewpoint 0 ('a'): missing key 'included'");
  // Non-finite poses: JSON has no NaN literal, and a number that overflows is refused.
  EXPECT_EQ(errorOf(replaceFirst(kFive, "[1,0,0,3,", "[1,0,0,1e999,")),
            "five_connectivity.json: malformed JSON: [json.exception.out_of_range.406] number overflow parsing '1e999'");
  EXPECT_NE(errorOf(replaceFirst(kFive, "[1,0,0,3,", "[1,0,0,NaN,")).find("five_connectivity.json: byte"),
            std::string::npos);
  // Duplicate ids.
  EXPECT_EQ(errorOf(replaceFirst(kFive, "\"image_id\":\"d\"", "\"image_id\":\"b\"")),
            "five_connectivity.json: viewpoint 3 ('b'): duplicate image_id (also viewpoint 1)");
}

TEST(NavGraph, ManyEmptyViewpointsFailBeforeAnyMatrixIsAllocated) {
  // 60,000 empty objects (180 KB): the n x n matrices would take 7 GB if allocated first.
  std::string text = "[";
  for (int i = 0; i < 60000; ++i) text += i ? ",{}" : "{}";
  text += "]";
  struct rusage before {}, after {};
  getrusage(RUSAGE_SELF, &before);
  EXPECT_EQ(errorOf(text), "five_connectivity.json: viewpoint 0: missing key 'image_id'");
  getrusage(RUSAGE_SELF, &after);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256L * 1024) << "kB of peak memory taken by the failed parse";
}

TEST(NavGraphSet, LoadsFolderAndReportsMissingFiles) {
  const std::string dir = justask::testing::freshDir("graphset");
  writeFileAtomic(dir + "/five_connectivity.json", kFive);
  writeFileAtomic(dir + "/scans.txt", "five\n\n");
  auto set = NavGraphSet::load(dir);
  ASSERT_EQ(set.size(), 1);
  EXPECT_EQ(set.get("five").size(), 5);
  EXPECT_EQ(set.find("other"), -1);
  try {
    set.get("other");
    FAIL();
  } catch (const NotFound& e) {
    EXPECT_NE(std::string(e.what()).find("unknown scan 'other'"), std::string::npos);
  }
  // One file directly.
  EXPECT_EQ(NavGraphSet::load(dir + "/five_connectivity.json").at(0).scan(), "five");
  // scans.txt names a scan without a file.
  writeFileAtomic(dir + "/scans.txt", "five\nmissing\n");
  try {
    NavGraphSet::load(dir);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_connectivity.json"), std::string::npos) << e.what();
  }
  // No scans.txt.
  const std::string empty = justask::testing::freshDir("graphset_empty");
  try {
    NavGraphSet::load(empty);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("scans.txt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(NavGraphSet::load(empty + "/nope"), IoError);
}

TEST(NavGraphRealData, All90ScansLoad) {
  JUSTASK_REQUIRE_SHARED_DATA();
  const auto set = NavGraphSet::load(justask::testing::connectivityDir());
  ASSERT_EQ(set.size(), 90);
  int panoramas = 0, included = 0;
  size_t edges = 0;
  double length = 0;
  for (int s = 0; s < set.size(); ++s) {
    const NavGraph& g = set.at(s);
    panoramas += g.size();
    included += g.numIncluded();
    edges += g.edges().size();
    for (const auto& e : g.edges()) length += e.weight;
  }
  EXPECT_EQ(panoramas, 10800);
  EXPECT_EQ(included, 10567);
  EXPECT_EQ(edges, 21468u);
  EXPECT_NEAR(length / double(edges), 2.27, 0.005);  // mean edge length, metres
  // Round trip of a real scan through the writer.
  const NavGraph& g = set.at(0);
  auto again = NavGraph::parse(g.scan(), g.toJson(), "rewritten");
  EXPECT_EQ(again->edges().size(), g.edges().size());
  EXPECT_EQ(again->viewpoint(3).pose, g.viewpoint(3).pose);
}

}  // namespace
}  // namespace justask::navgraph

#include "justask/navgraph/graph_stats.h"

namespace justask::navgraph {
namespace {

TEST(GraphStats, CountsComponentsAndDegrees) {
  NavGraphSet set;
  set.add(NavGraph::parse("five", kFive, "five.json"));
  const GraphStats st = computeGraphStats(set);
  EXPECT_EQ(st.scans, 1);
  EXPECT_EQ(st.viewpoints, 5);
  EXPECT_EQ(st.included, 4);
  EXPECT_EQ(st.edges, 3u);
  EXPECT_NEAR(st.meanEdge, (2 + 2 + 3) / 3.0, 1e-12);
  EXPECT_NEAR(st.meanDegree, 6 / 4.0, 1e-12);
  EXPECT_EQ(st.maxDegree, 3);
  EXPECT_EQ(st.components, 1);
  EXPECT_EQ(st.isolated, 0);
  EXPECT_NE(formatGraphStats(st).find("edges 3"), std::string::npos);
}

TEST(GraphStatsRealData, MatterportFigures) {
  JUSTASK_REQUIRE_SHARED_DATA();
  const GraphStats st = computeGraphStats(NavGraphSet::load(justask::testing::connectivityDir()));
  EXPECT_EQ(st.included, 10567);
  EXPECT_EQ(st.edges, 21468u);
  EXPECT_NEAR(st.meanEdge, 2.27, 0.005);
  EXPECT_NEAR(st.meanDegree, 4.06, 0.05);
  EXPECT_EQ(st.maxDegree, 13);
}

}  // namespace
}  // namespace justask::navgraph
