// T_a / T_b splits, interaction logs and augmented tasks (tasks/exploration.h), on a tiny
// procedural dataset and (as ExplorationOnR2R) on real R2R data.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/tasks/exploration.h"
#include "procedural_data.h"
#include "test_util.h"

namespace {

using namespace justask;
using namespace justask::navgraph;
using namespace justask::tasks;
using justask::testing::DataSource;
using justask::testing::freshDir;
using justask::testing::messageOf;

TEST(Exploration, SplitSizesFollowThePaper) {
  EXPECT_EQ(explorationSize(2349), 1500u);  // R2R val_unseen: 1500 / 849
  EXPECT_EQ(explorationSize(100), 64u);
  EXPECT_EQ(explorationSize(0), 0u);
  EXPECT_EQ(parseSplitKind("random"), SplitKind::Random);
  EXPECT_NE(messageOf<InvalidArgument>([] { parseSplitKind("shuffled"); }).find("shuffled"), std::string::npos);
}

JUSTASK_DATA_TEST(Exploration, DisjointSplitSharesHousesNotPaths) {
  const auto tasks = TaskSet::load(data.tasks);
  const auto [a, b] = splitTasks(tasks, SplitKind::Disjoint);
  const size_t n = tasks.episodes().size();
  EXPECT_EQ(a.episodes().size() + b.episodes().size(), n);
  EXPECT_GE(a.episodes().size(), explorationSize(n));
  EXPECT_LT(a.episodes().size(), explorationSize(n) + 5);  // whole paths: a few instructions over
  std::set<std::string> pathsA, scansA, scansB;
  for (const auto& t : a.tasks()) pathsA.insert(t.pathId), scansA.insert(t.scan);
  for (const auto& t : b.tasks()) {
    EXPECT_EQ(pathsA.count(t.pathId), 0u) << t.pathId;
    scansB.insert(t.scan);
  }
  size_t shared = 0;
  for (const auto& s : scansB) shared += scansA.count(s);
  EXPECT_GT(shared, 0u);
  std::set<std::string> all(scansA);
  all.insert(scansB.begin(), scansB.end());
  const auto scans = tasks.scans();  // each once, in order of first appearance
  EXPECT_EQ(scans.size(), all.size());
  EXPECT_EQ(std::set<std::string>(scans.begin(), scans.end()), all);
  EXPECT_EQ(scans.front(), tasks.tasks().front().scan);
  EXPECT_EQ(a.find(tasks.episodes().front().instrId)->instrId, tasks.episodes().front().instrId);

  // A file grouped by house (as generated datasets are): T_a still takes about 64% of every
  // house, so the two parts share the houses.
  std::vector<R2RTask> sorted = tasks.tasks();
  std::stable_sort(sorted.begin(), sorted.end(), [](const R2RTask& x, const R2RTask& y) { return x.scan < y.scan; });
  TaskSet grouped;
  for (const auto& t : sorted) grouped.add(t);
  const auto [ga, gb] = splitTasks(grouped, SplitKind::Disjoint);
  EXPECT_EQ(ga.episodes().size(), a.episodes().size());
  std::map<std::string, std::pair<size_t, size_t>> perHouse;  // paths in T_a, T_b
  for (const auto& t : ga.tasks()) ++perHouse[t.scan].first;
  for (const auto& t : gb.tasks()) ++perHouse[t.scan].second;
  for (const auto& [scan, c] : perHouse) {
    const size_t total = c.first + c.second;
    if (total < 4) continue;
    EXPECT_GT(c.second, 0u) << scan;
    EXPECT_NEAR(double(c.first) / double(total), 0.64, 0.2) << scan << ": " << c.first << " of " << total;
  }
}

JUSTASK_DATA_TEST(Exploration, RandomSplitPermutesInstructions) {
  const auto tasks = TaskSet::load(data.tasks);
  const auto [a, b] = splitTasks(tasks, SplitKind::Random, 7);
  const size_t n = tasks.episodes().size();
  EXPECT_EQ(a.episodes().size(), explorationSize(n));
  EXPECT_EQ(b.episodes().size(), n - explorationSize(n));
  // Every instruction exactly once, as <path_id>_<k>_0 with its own path.
  std::map<std::string, int> seen;
  std::set<std::string> pathsA;
  size_t pathsInBoth = 0;
  for (const auto* s : {&a, &b}) {
    for (const auto& e : s->episodes()) {
      const auto& t = s->task(e);
      ASSERT_EQ(t.instructions.size(), 1u);
      ASSERT_EQ(e.instrId.substr(e.instrId.size() - 2), "_0");
      const std::string original = e.instrId.substr(0, e.instrId.size() - 2);
      const auto* o = tasks.find(original);
      ASSERT_NE(o, nullptr) << original;
      EXPECT_EQ(tasks.instruction(*o), t.instructions[0]);
      EXPECT_EQ(tasks.task(*o).path, t.path);
      ++seen[original];
      const std::string path = tasks.task(*o).pathId;
      if (s == &a) pathsA.insert(path);
      else pathsInBoth += pathsA.count(path);
    }
  }
  EXPECT_EQ(seen.size(), n);
  EXPECT_GT(pathsInBoth, 0u);  // paths may repeat across T_a and T_b
  const auto again = splitTasks(tasks, SplitKind::Random, 7);
  EXPECT_EQ(again.first.episodes().front().instrId, a.episodes().front().instrId);
}

InteractionRecord sampleRecord(const std::string& id, std::vector<std::string> vps, std::optional<bool> reached) {
  InteractionRecord r;
  r.instrId = id;
  r.scan = "scanA";
  r.instruction = "walk past the sofa and stop at the door";
  r.policy = "asa";
  for (size_t i = 0; i < vps.size(); ++i) r.states.push_back({vps[i], 0.5 * double(i), 0.0});
  r.questions.push_back({1, vps[1], 0.5, vps.size() > 2 ? vps[2] : vps[1], 2, "asa/" + id + "_q0.png"});
  r.reachedGoal = reached;
  return r;
}

TEST(Exploration, InteractionLogRoundTripsAndNamesBadLines) {
  const std::string dir = freshDir("interaction_log");
  const std::vector<InteractionRecord> log = {sampleRecord("1_0", {"a", "b", "b", "c"}, true),
                                              sampleRecord("2_1", {"a", "b", "c"}, std::nullopt)};
  writeInteractionLog(dir + "/log.jsonl", log);
  const auto back = readInteractionLog(dir + "/log.jsonl");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].instrId, "1_0");
  EXPECT_EQ(back[0].states.size(), 4u);
  EXPECT_DOUBLE_EQ(back[0].states[3].heading, 1.5);
  ASSERT_EQ(back[0].questions.size(), 1u);
  EXPECT_EQ(back[0].questions[0].answer, "b");
  EXPECT_EQ(back[0].questions[0].answerLabel, 2);
  EXPECT_EQ(back[0].questions[0].snapshot, "asa/1_0_q0.png");
  EXPECT_TRUE(back[0].reachedGoal.value());
  EXPECT_FALSE(back[1].reachedGoal.has_value());
  EXPECT_EQ(interactionToJson(back[1]), interactionToJson(log[1]));

  const std::string bad = interactionToJson(log[0]) + "\n{\"instr_id\": \"3_0\", \"scan\": \"s\", \"instruction\": \"go\"}\n";
  const std::string m = messageOf<FormatError>([&] { parseInteractionLog(bad, "people.jsonl"); });
  EXPECT_NE(m.find("people.jsonl"), std::string::npos) << m;
  EXPECT_NE(m.find("line 2"), std::string::npos) << m;
  EXPECT_NE(m.find("states"), std::string::npos) << m;
  const std::string badStep =
      "{\"instr_id\": \"3_0\", \"scan\": \"s\", \"instruction\": \"go\", \"states\": [{\"viewpoint\": \"a\", "
      "\"heading\": 0}], \"questions\": [{\"step\": 4, \"viewpoint\": \"a\", \"answer\": \"b\"}]}";
  EXPECT_NE(messageOf<FormatError>([&] { parseInteractionLog(badStep, "x.jsonl"); }).find("'step'"), std::string::npos);
}

// A person's record (justask serve): answer times, "I don't know", who answered, the session.
TEST(Exploration, APersonsRecordKeepsAnswerTimesAndTheSession) {
  InteractionRecord r;
  r.instrId = "7_0";
  r.scan = "house1";
  r.instruction = "go";
  r.policy = "mc";
  r.answeredBy = "person";
  r.session = "0123456789abcdef";
  r.states = {{"a", 0.5, 0}, {"b", 1.0, 0}};
  r.reachedGoal = true;
  InteractionQuestion q;
  q.step = 0;
  q.viewpoint = "a";
  q.answer = "b";
  q.answerLabel = 2;
  q.answerSeconds = 3.25;
  r.questions.push_back(q);
  q.step = 1;
  q.viewpoint = "b";
  q.answerLabel = -1;
  q.answerSeconds = 0.5;
  q.dontKnow = true;
  r.questions.push_back(q);
  const std::string line = interactionToJson(r);
  EXPECT_NE(line.find("\"answer_seconds\":3.25"), std::string::npos) << line;
  const auto back = parseInteractionLog(line + "\n", "person.jsonl");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].answeredBy, "person");
  EXPECT_EQ(back[0].session, "0123456789abcdef");
  ASSERT_EQ(back[0].questions.size(), 2u);
  EXPECT_DOUBLE_EQ(back[0].questions[0].answerSeconds, 3.25);
  EXPECT_FALSE(back[0].questions[0].dontKnow);
  EXPECT_TRUE(back[0].questions[1].dontKnow);
  EXPECT_EQ(back[0].questions[1].answerLabel, -1);
  // An oracle's record has none of these keys.
  InteractionRecord o = r;
  o.answeredBy.clear();
  o.session.clear();
  for (auto& oq : o.questions) oq.answerSeconds = -1, oq.dontKnow = false;
  const std::string plain = interactionToJson(o);
  for (const char* key : {"answer_seconds", "dont_know", "answered_by", "session"}) {
    EXPECT_EQ(plain.find(key), std::string::npos) << key;
  }
  EXPECT_THROW(parseInteractionLog(R"({"instr_id":"1_0","scan":"s","instruction":"i","states":[{"viewpoint":"a","heading":0}],)"
                                   R"("questions":[{"step":0,"viewpoint":"a","answer":"a","dont_know":"no"}]})",
                                   "bad.jsonl"),
               FormatError);
}

TEST(Exploration, AugmentedTasksAreTheTraversedPaths) {
  const std::vector<InteractionRecord> log = {sampleRecord("1_0", {"a", "b", "b", "a", "c"}, true),
                                              sampleRecord("2_0", {"a", "b", "c"}, false),  // missed the goal
                                              sampleRecord("3_0", {"a", "a"}, true),         // never moved
                                              sampleRecord("4_0", {"c", "b"}, std::nullopt)};
  const auto tasks = augmentedTasks(log);
  ASSERT_EQ(tasks.tasks().size(), 2u);
  EXPECT_EQ(tasks.tasks()[0].path, (std::vector<std::string>{"a", "b", "a", "c"}));  // the detour is kept
  EXPECT_EQ(tasks.tasks()[0].instructions, std::vector<std::string>{log[0].instruction});
  EXPECT_DOUBLE_EQ(tasks.tasks()[0].heading, 0.0);
  EXPECT_NE(tasks.find("1_0_0"), nullptr);
  EXPECT_EQ(tasks.tasks()[1].pathId, "4_0");
  EXPECT_EQ(augmentedTasks(log, 1).tasks().size(), 1u);
  const auto twice = augmentedTasks({log[0], log[0]});
  ASSERT_EQ(twice.tasks().size(), 2u);
  EXPECT_EQ(twice.tasks()[1].pathId, "1_0_r1");
}

JUSTASK_DATA_TEST(Exploration, AugmentedTasksRefuseStepsOffTheGraph) {
  const auto tasks = TaskSet::load(data.tasks);
  const auto& t = tasks.tasks().front();
  const auto graphs = NavGraphSet::load(data.connectivity, {t.scan});
  InteractionRecord r = sampleRecord("9_0", t.path, true);
  r.scan = t.scan;
  EXPECT_EQ(augmentedTasks({r}, 0, &graphs).tasks().front().path, t.path);
  std::swap(r.states[0], r.states.back());  // the goal first: not one step from the next viewpoint
  const std::string m = messageOf<FormatError>([&] { augmentedTasks({r}, 0, &graphs); });
  EXPECT_NE(m.find("9_0"), std::string::npos) << m;
  EXPECT_NE(m.find("not an edge"), std::string::npos) << m;
}

}  // namespace

namespace {

JUSTASK_DATA_TEST(Exploration, PreExplorationPathsAreNewShortestPathsInTheNewScans) {
  const auto tasks = TaskSet::load(data.tasks);
  std::set<std::string> scanSet;
  for (const auto& t : tasks.tasks()) scanSet.insert(t.scan);
  // Six houses (the procedural dataset has four), 20 paths in each.
  const auto six = std::next(scanSet.begin(), std::min<long>(6, long(scanSet.size())));
  const std::vector<std::string> scans(scanSet.begin(), six);
  const auto graphs = NavGraphSet::load(data.connectivity, scans);
  PathSampleOptions o;
  o.count = 20 * scans.size();
  const TaskSet paths = samplePaths(graphs, scans, o, tasks);
  ASSERT_EQ(paths.tasks().size(), o.count);
  EXPECT_TRUE(paths.episodes().empty());  // no instructions until the speaker writes them
  std::set<std::tuple<std::string, std::string, std::string>> excluded, seen;
  for (const auto& t : tasks.tasks()) {
    excluded.insert({t.scan, t.path.front(), t.path.back()});
    excluded.insert({t.scan, t.path.back(), t.path.front()});
  }
  std::map<std::string, int> perScan;
  for (const auto& t : paths.tasks()) {
    ++perScan[t.scan];
    EXPECT_EQ(excluded.count({t.scan, t.path.front(), t.path.back()}), 0u) << t.pathId << " is an evaluation path";
    EXPECT_TRUE(seen.insert({t.scan, t.path.front(), t.path.back()}).second) << t.pathId << " repeats a path";
    const NavGraph& g = graphs.get(t.scan);
    const int s = g.index(t.path.front()), e = g.index(t.path.back());
    std::vector<std::string> shortest;
    for (int v : g.shortestPath(s, e)) shortest.push_back(g.viewpoint(v).id);
    EXPECT_EQ(t.path, shortest) << t.pathId;
    EXPECT_GE(t.path.size(), 5u);
    EXPECT_LE(t.path.size(), 7u);
    EXPECT_GE(g.distance(s, e), 5.0);
    EXPECT_LE(g.distance(s, e), 20.0);
    EXPECT_NEAR(t.distance, g.distance(s, e), 0.006);
    EXPECT_GE(t.heading, 0.0);
    EXPECT_LT(t.heading, 6.2832);
  }
  ASSERT_EQ(perScan.size(), scans.size());
  for (const auto& [scan, n] : perScan) EXPECT_EQ(n, 20) << scan;  // taken in turn
  EXPECT_EQ(paths.tasks().front().pathId, "pre_1");

  const TaskSet again = samplePaths(graphs, scans, o, tasks);
  o.seed = 2;
  const TaskSet other = samplePaths(graphs, scans, o, tasks);
  size_t same = 0, differ = 0;
  for (size_t i = 0; i < paths.tasks().size(); ++i) {
    same += again.tasks()[i].path == paths.tasks()[i].path;
    differ += other.tasks()[i].path != paths.tasks()[i].path;
  }
  EXPECT_EQ(same, paths.tasks().size());
  EXPECT_GT(6 * differ, 5 * paths.tasks().size());  // more than 100 of 120

  o.count = 1000000;
  const std::string m = messageOf<InvalidArgument>([&] { samplePaths(graphs, {scans[0]}, o, tasks); });
  EXPECT_NE(m.find(scans[0]), std::string::npos) << m;
  EXPECT_NE(m.find("1000000"), std::string::npos) << m;
}

}  // namespace
