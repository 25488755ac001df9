// R2R tasks, trajectory files, metrics and the baseline agents.

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/tasks/baselines.h"
#include "justask/tasks/metrics.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/trajectory.h"
#include "navgraph/sim_fixtures.h"
#include "test_util.h"

namespace justask::tasks {
using namespace justask::navgraph;
namespace {

// a(0,0) - b(0,2) - c(0,4), d(3,2) beside b.
const char* kTasks = R"([
 {"distance": 4.0, "scan": "line", "path_id": 7, "path": ["a", "b", "c"], "heading": 0.0,
  "instructions": ["Walk straight to the end.", "Go forward twice."]},
 {"distance": 5.0, "scan": "line", "path_id": 8, "path": ["c", "b", "d"], "heading": 3.14,
  "instructions": ["Turn around and go right."]}
])";

using justask::testing::messageOf;
using fixtures::lineSet;

TEST(R2RTasks, LoadsAndExpandsEpisodes) {
  auto graphs = lineSet();
  const TaskSet ts = TaskSet::parse(kTasks, "R2R_x.json", graphs.get());
  ASSERT_EQ(ts.tasks().size(), 2u);
  ASSERT_EQ(ts.episodes().size(), 3u);
  EXPECT_EQ(ts.episodes()[0].instrId, "7_0");
  EXPECT_EQ(ts.episodes()[1].instrId, "7_1");
  EXPECT_EQ(ts.episodes()[2].instrId, "8_0");
  EXPECT_EQ(ts.instruction(*ts.find("7_1")), "Go forward twice.");
  EXPECT_EQ(ts.find("9_0"), nullptr);
  EXPECT_DOUBLE_EQ(ts.tasks()[1].heading, 3.14);
  EXPECT_TRUE(ts.tasks()[0].hasGoal());
  // Save and load back.
  const std::string dir = justask::testing::freshDir("tasks");
  ts.save(dir + "/R2R_y.json");
  const TaskSet again = TaskSet::load(dir + "/R2R_y.json", graphs.get());
  EXPECT_EQ(again.episodes().size(), 3u);
  EXPECT_EQ(again.tasks()[1].path, ts.tasks()[1].path);
  EXPECT_TRUE(nlohmann::json::parse(readFile(dir + "/R2R_y.json"))[0]["path_id"].is_number_integer());
  // The start-only test format: no distance, only the start viewpoint.
  const TaskSet test = TaskSet::parse(
      R"([{"scan":"line","path_id":"t1","path":["a"],"heading":1.0,"instructions":["x"]}])", "R2R_test.json",
      graphs.get());
  EXPECT_FALSE(test.tasks()[0].hasGoal());
  EXPECT_TRUE(std::isnan(test.tasks()[0].distance));
  EXPECT_EQ(test.episodes()[0].instrId, "t1_0");
}

TEST(R2RTasks, UnreachableGoalIsRefusedAtLoad) {
  // Two included viewpoints without an edge: eval would score the task with a null distance.
  auto set = std::make_shared<NavGraphSet>();
  set->add(NavGraph::fromData("islands", {fixtures::makeViewpoint("p", 0, 0, 1.5), fixtures::makeViewpoint("q", 5, 0, 1.5)},
                              std::vector<uint8_t>(4, 0)));
  EXPECT_EQ(messageOf<FormatError>([&] {
              TaskSet::parse(R"([{"scan":"islands","path_id":1,"path":["p","q"],"heading":0,"instructions":["go"]}])",
                             "R2R_islands.json", set.get());
            }),
            "R2R_islands.json: entry 0 (path_id 1): key 'path': the goal 'q' cannot be reached from the start 'p' in "
            "the graph of scan 'islands'");
}

TEST(R2RTasks, BadInputNamesFileEntryAndKey) {
  auto graphs = lineSet();
  auto err = [&](const std::string& text) {
    return messageOf<FormatError>([&] { TaskSet::parse(text, "R2R_bad.json", graphs.get()); });
  };
  EXPECT_EQ(err(R"({"a":1})"), "R2R_bad.json: top level: expected an array of tasks, got object");
  EXPECT_EQ(err(R"([{"scan":"line","path":["a"],"heading":0,"instructions":[]}])"),
            "R2R_bad.json: entry 0: missing key 'path_id'");
  EXPECT_EQ(err(R"([{"scan":"line","path_id":3,"path":["a","q"],"heading":0,"instructions":[]}])"),
            "R2R_bad.json: entry 0 (path_id 3): key 'path' entry 1: unknown viewpoint 'q' in scan 'line'");
  EXPECT_EQ(err(R"([{"scan":"line","path_id":3,"path":["a","x"],"heading":0,"instructions":[]}])"),
            "R2R_bad.json: entry 0 (path_id 3): key 'path' entry 1: viewpoint 'x' is excluded from the graph of scan 'line'");
  EXPECT_NE(err(R"([{"scan":"zz","path_id":3,"path":["a"],"heading":0,"instructions":[]}])")
                .find("key 'scan': unknown scan 'zz'"),
            std::string::npos);
  EXPECT_EQ(err(R"([{"scan":"line","path_id":3,"path":["a"],"heading":"north","instructions":[]}])"),
            "R2R_bad.json: entry 0 (path_id 3): key 'heading': expected a number, got string");
  EXPECT_EQ(err(R"([{"scan":"line","path_id":3,"path":["a"],"heading":0,"instructions":[5]}])"),
            "R2R_bad.json: entry 0 (path_id 3): key 'instructions' entry 0: expected a string, got number");
  EXPECT_EQ(err(R"([{"scan":"line","path_id":3,"path":["a"],"heading":0,"instructions":[]},
                    {"scan":"line","path_id":3,"path":["b"],"heading":0,"instructions":[]}])"),
            "R2R_bad.json: entry 1 (path_id 3): duplicate path_id 3");
  EXPECT_NE(err("[{").find("R2R_bad.json: byte"), std::string::npos);
  EXPECT_NE(messageOf<IoError>([] { TaskSet::load("/nonexistent/R2R_q.json"); }).find("/nonexistent/R2R_q.json"),
            std::string::npos);
}

TEST(Trajectories, RoundTripWithAskEvents) {
  std::vector<Trajectory> ts(2);
  ts[0].instrId = "7_0";
  ts[0].path = {{"a", 0.0, 0.0}, {"a", 0.5235987755982988, 0.0}, {"b", 0.5235987755982988, -0.1}};
  ts[0].asks = {{1, "a", "b"}};
  ts[1].instrId = "8_0";
  ts[1].path = {{"c", 3.0, 0.0}};
  const std::string dir = justask::testing::freshDir("traj");
  writeTrajectories(dir + "/t.json", ts);
  const auto back = readTrajectories(dir + "/t.json");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].path.size(), 3u);
  EXPECT_EQ(back[0].path[2].viewpoint, "b");
  EXPECT_EQ(back[0].path[1].heading, 0.5235987755982988);  // full precision
  EXPECT_EQ(back[0].path[2].elevation, -0.1);
  ASSERT_EQ(back[0].asks.size(), 1u);
  EXPECT_EQ(back[0].asks[0].step, 1);
  EXPECT_EQ(back[0].asks[0].answer, "b");
  EXPECT_TRUE(back[1].asks.empty());
  // Legacy files have no "asks" key at all.
  EXPECT_FALSE(nlohmann::json::parse(readFile(dir + "/t.json"))[1].contains("asks"));
}

TEST(Trajectories, BadInput) {
  auto err = [](const std::string& text) {
    return messageOf<FormatError>([&] { parseTrajectories(text, "traj.json"); });
  };
  EXPECT_EQ(err(R"([{"trajectory":[["a",0,0]]}])"), "traj.json: entry 0: key 'instr_id': expected a string");
  EXPECT_EQ(err(R"([{"instr_id":"1_0","trajectory":[["a",0,0]]},{"instr_id":"1_0","trajectory":[["a",0,0]]}])"),
            "traj.json: entry 1 (instr_id 1_0): duplicate instr_id");
  EXPECT_EQ(err(R"([{"instr_id":"1_0","trajectory":[["a","x",0]]}])"),
            "traj.json: entry 0 (instr_id 1_0): trajectory entry 0: heading must be a number, got string");
  EXPECT_EQ(err(R"([{"instr_id":"1_0","trajectory":[["a",0,0]],"asks":[{"step":3}]}])"),
            "traj.json: entry 0 (instr_id 1_0): ask 0: step 3 outside the trajectory (0..0)");
  EXPECT_EQ(err(R"([{"instr_id":"1_0","trajectory":[["a",0,0]],"asks":[{"step":0,"viewpoint":"b"}]}])"),
            "traj.json: entry 0 (instr_id 1_0): ask 0: viewpoint 'b' is not trajectory entry 0 ('a')");
  EXPECT_EQ(err(R"([{"instr_id":"1_0","trajectory":[]}])"),
            "traj.json: entry 0 (instr_id 1_0): key 'trajectory': expected a non-empty array of [viewpoint, heading, elevation]");
}

Trajectory traj(const std::string& id, std::vector<std::string> vps, std::vector<AskEvent> asks = {}) {
  Trajectory t;
  t.instrId = id;
  for (auto& v : vps) t.path.push_back({v, 0.0, 0.0});
  t.asks = std::move(asks);
  return t;
}

TEST(Metrics, HandComputedEpisode) {
  auto graphs = lineSet();
  const TaskSet ts = TaskSet::parse(kTasks, "R2R_x.json", graphs.get());
  Evaluator ev(*graphs, ts);
  // Goal c; the agent goes a -> b -> d, turning once in place at b.
  const EpisodeScore s = ev.score(traj("7_0", {"a", "b", "b", "d"}, {{1, "b", "c"}}));
  EXPECT_DOUBLE_EQ(s.navError, 5.0);     // d -> b -> c
  EXPECT_DOUBLE_EQ(s.oracleError, 2.0);  // at b
  EXPECT_FALSE(s.success);
  EXPECT_TRUE(s.oracleSuccess);
  EXPECT_DOUBLE_EQ(s.length, 5.0);
  EXPECT_DOUBLE_EQ(s.shortest, 4.0);
  EXPECT_DOUBLE_EQ(s.spl, 0.0);
  // DTW of [a, b, d] against [a, b, c] is 5 (worked by hand).
  EXPECT_NEAR(s.ndtw, std::exp(-5.0 / (3.0 * 3)), 1e-12);
  EXPECT_DOUBLE_EQ(s.sdtw, 0.0);
  EXPECT_EQ(s.steps, 3);
  EXPECT_EQ(s.moves, 2);
  EXPECT_EQ(s.questions, 1);

  // Success with a detour: a -> b -> d -> b -> c.
  const EpisodeScore t = ev.score(traj("7_1", {"a", "b", "d", "b", "c"}));
  EXPECT_TRUE(t.success);
  EXPECT_DOUBLE_EQ(t.length, 10.0);
  EXPECT_DOUBLE_EQ(t.spl, 0.4);
  EXPECT_DOUBLE_EQ(t.sdtw, t.ndtw);
  EXPECT_LT(t.ndtw, 1.0);
  const EpisodeScore u = ev.score(traj("8_0", {"c", "b", "d"}));
  EXPECT_DOUBLE_EQ(u.ndtw, 1.0);
  EXPECT_DOUBLE_EQ(u.spl, 1.0);

  const auto scores = ev.scoreAll({traj("7_0", {"a", "b", "b", "d"}, {{1, "b", "c"}}),
                                   traj("7_1", {"a", "b", "d", "b", "c"}),
                                   traj("8_0", {"c", "b", "d"}, {{0, "c", "b"}, {1, "b", "d"}})});
  const MetricSummary m = Evaluator::summarize(scores);
  EXPECT_EQ(m.episodes, 3u);
  EXPECT_NEAR(m.successRate, 2.0 / 3, 1e-12);
  EXPECT_NEAR(m.oracleSuccessRate, 1.0, 1e-12);
  EXPECT_NEAR(m.navError, 5.0 / 3, 1e-12);
  EXPECT_NEAR(m.questions, 1.0, 1e-12);
  EXPECT_NEAR(m.moveSteps, (2 + 4 + 2) / 3.0, 1e-12);
  EXPECT_NEAR(m.askPercentage, 3.0 / (3 + 8), 1e-12);
  EXPECT_DOUBLE_EQ(m.wrongAnswers, 0.0);  // every answer above continues a shortest path
  EXPECT_DOUBLE_EQ(m.questionsAtGoal, 0.0);
  // Answers: b -> d leads away from c (wrong), d -> b back toward it (right), STOP at the goal c
  // (right); at goal d, "go to b" is wrong; an unrecorded answer is not judged.
  const EpisodeScore w = ev.score(traj("7_1", {"a", "b", "d", "b", "c"}, {{1, "b", "d"}, {2, "d", "b"}, {4, "c", "c"}}));
  EXPECT_EQ(w.questions, 3);
  EXPECT_EQ(w.wrongAnswers, 1);
  EXPECT_EQ(w.questionsAtGoal, 1);
  const EpisodeScore x = ev.score(traj("8_0", {"c", "b", "d"}, {{2, "d", "b"}, {0, "c", ""}}));
  EXPECT_EQ(x.wrongAnswers, 1);
  EXPECT_EQ(x.questionsAtGoal, 1);
  EXPECT_NE(messageOf<InvalidArgument>([&] { ev.score(traj("8_0", {"c", "b"}, {{1, "b", "zz"}})); })
                .find("unknown answer viewpoint 'zz'"),
            std::string::npos);
  const auto j = nlohmann::json::parse(scoresToJson(m, scores));
  EXPECT_NEAR(j["summary"]["success_rate"].get<double>(), 2.0 / 3, 1e-12);
  EXPECT_EQ(j["episodes"].size(), 3u);
  EXPECT_EQ(j["episodes"][0]["wrong_answers"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(j["summary"]["questions_at_goal"].get<double>(), 0.0);
}

TEST(Metrics, RejectsInvalidTrajectories) {
  auto graphs = lineSet();
  const TaskSet ts = TaskSet::parse(kTasks, "R2R_x.json", graphs.get());
  Evaluator ev(*graphs, ts);
  auto err = [&](const Trajectory& t) { return messageOf<InvalidArgument>([&] { ev.score(t); }); };
  EXPECT_EQ(err(traj("7_0", {"b", "c"})), "trajectory 7_0: starts at 'b' but the episode starts at 'a'");
  EXPECT_EQ(err(traj("7_0", {"a", "c"})),
            "trajectory 7_0: entry 1: moves from 'a' to 'c', which no graph edge joins");
  EXPECT_EQ(err(traj("7_0", {"a", "zz"})), "trajectory 7_0: entry 1: unknown viewpoint 'zz' in scan 'line'");
  EXPECT_EQ(err(traj("9_0", {"a"})), "trajectory 9_0: no such episode in the task file");
  EXPECT_EQ(messageOf<InvalidArgument>([&] { ev.scoreAll({traj("7_0", {"a"})}); }),
            "2 episode(s) of the task file have no trajectory, e.g. 7_1 8_0");
  const TaskSet test = TaskSet::parse(
      R"([{"scan":"line","path_id":"t1","path":["a"],"heading":1.0,"instructions":["x"]}])", "R2R_test.json");
  Evaluator evTest(*graphs, test);
  EXPECT_NE(messageOf<InvalidArgument>([&] { evTest.score(traj("t1_0", {"a"})); }).find("no goal"),
            std::string::npos);
}

TEST(Baselines, ShortestReachesEveryGoalOnAFixture) {
  auto graphs = lineSet();
  const TaskSet ts = TaskSet::parse(kTasks, "R2R_x.json", graphs.get());
  const auto trajs = runBaseline(BaselineAgent::Shortest, graphs, ts, 1, 2);
  Evaluator ev(*graphs, ts);
  const auto m = Evaluator::summarize(ev.scoreAll(trajs));
  EXPECT_DOUBLE_EQ(m.successRate, 1.0);
  EXPECT_DOUBLE_EQ(m.navError, 0.0);
  EXPECT_DOUBLE_EQ(m.spl, 1.0);
  // 8_0 starts at c facing 3.14 (snapped to 180 degrees): b is ahead, so it moves at once;
  // then d is 90 degrees to the left: left turns (two or three: the second one leaves d at
  // the 30-degree edge) before the move. Every action is recorded.
  const auto& t = trajs[2];
  ASSERT_EQ(t.instrId, "8_0");
  std::vector<std::string> vps;
  for (const auto& p : t.path) vps.push_back(p.viewpoint);
  ASSERT_GE(vps.size(), 5u);
  ASSERT_LE(vps.size(), 6u);
  EXPECT_EQ(vps.front(), "c");
  EXPECT_EQ(vps.back(), "d");
  for (size_t k = 1; k + 1 < vps.size(); ++k) EXPECT_EQ(vps[k], "b");
  EXPECT_LT(t.path[2].heading, t.path[1].heading);  // turning left
  EXPECT_THROW(parseBaselineAgent("greedy"), InvalidArgument);
}

TEST(R2RRealData, BaselinesOnValSeen) {
  JUSTASK_REQUIRE_SHARED_DATA();
  auto graphs = std::make_shared<const NavGraphSet>(NavGraphSet::load(justask::testing::connectivityDir()));
  const TaskSet val = TaskSet::load(justask::testing::r2rDir() + "/R2R_val_seen.json", graphs.get());
  EXPECT_EQ(val.tasks().size(), 340u);
  EXPECT_EQ(val.episodes().size(), 1021u);
  Evaluator ev(*graphs, val);

  const auto shortest = Evaluator::summarize(ev.scoreAll(runBaseline(BaselineAgent::Shortest, graphs, val)));
  EXPECT_DOUBLE_EQ(shortest.successRate, 1.0);
  EXPECT_NEAR(shortest.navError, 0.0, 1e-12);
  EXPECT_NEAR(shortest.length, 10.19, 0.01);
  EXPECT_NEAR(shortest.spl, 1.0, 1e-9);
  EXPECT_NEAR(shortest.ndtw, 1.0, 1e-9);

  const auto stop = Evaluator::summarize(ev.scoreAll(runBaseline(BaselineAgent::Stop, graphs, val)));
  EXPECT_NEAR(stop.navError, 10.19, 0.01);
  EXPECT_DOUBLE_EQ(stop.successRate, 0.0);
  EXPECT_DOUBLE_EQ(stop.length, 0.0);

  // The random agent: every move follows an edge (scoring would throw otherwise), it is
  // reproducible from its seed, and it is far from the shortest agent.
  const auto r1 = runBaseline(BaselineAgent::Random, graphs, val, 3);
  const auto r2 = runBaseline(BaselineAgent::Random, graphs, val, 3);
  ASSERT_EQ(r1.size(), r2.size());
  for (size_t i = 0; i < r1.size(); ++i) ASSERT_EQ(r1[i].path.size(), r2[i].path.size());
  const auto random = Evaluator::summarize(ev.scoreAll(r1));
  EXPECT_GT(random.successRate, 0.05);
  EXPECT_LT(random.successRate, 0.35);
  EXPECT_LE(random.moveSteps, 5.0);
}

TEST(R2RRealData, TrainSplitValidatesAgainstTheGraphs) {
  JUSTASK_REQUIRE_SHARED_DATA();
  const auto graphs = NavGraphSet::load(justask::testing::connectivityDir());
  const TaskSet train = TaskSet::load(justask::testing::r2rDir() + "/R2R_train.json", &graphs);
  EXPECT_EQ(train.tasks().size(), 4675u);
  EXPECT_EQ(train.episodes().size(), 14039u);
  // Every task's path is a walk along graph edges whose length matches its `distance`.
  for (const auto& t : train.tasks()) {
    const NavGraph& g = graphs.get(t.scan);
    double len = 0;
    for (size_t k = 1; k < t.path.size(); ++k) {
      const int a = g.index(t.path[k - 1]), b = g.index(t.path[k]);
      ASSERT_TRUE(g.adjacent(a, b)) << t.pathId;
      len += g.distance(a, b);
    }
    EXPECT_NEAR(len, t.distance, 0.02) << t.pathId;
  }
}

}  // namespace
}  // namespace justask::navgraph
