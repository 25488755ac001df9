#include "justask/tasks/exploration.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <random>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/navgraph/camera.h"

namespace justask::tasks {

using nlohmann::json;

SplitKind parseSplitKind(const std::string& name) {
  if (name == "disjoint") return SplitKind::Disjoint;
  if (name == "random") return SplitKind::Random;
  throw InvalidArgument("split kind must be 'disjoint' or 'random', got '" + name + "'");
}

std::string splitKindName(SplitKind kind) { return kind == SplitKind::Disjoint ? "disjoint" : "random"; }

size_t explorationSize(size_t episodes) {
  return std::min<size_t>(1500, size_t(std::lround(0.64 * double(episodes))));
}

std::pair<TaskSet, TaskSet> splitTasks(const TaskSet& tasks, SplitKind kind, uint64_t seed) {
  const size_t target = explorationSize(tasks.episodes().size());
  TaskSet a, b;
  if (kind == SplitKind::Disjoint) {
    // Whole paths, every house's first paths before its later ones: paths are taken in the
    // order of their relative position within their house (file order among equals), so T_a
    // holds about the same share of every house even when the file is grouped by house.
    const auto& all = tasks.tasks();
    std::unordered_map<std::string, size_t> perHouse, seen;
    for (const auto& t : all) ++perHouse[t.scan];
    std::vector<std::pair<double, size_t>> order;
    for (size_t i = 0; i < all.size(); ++i) {
      const size_t k = seen[all[i].scan]++;
      order.push_back({double(k) / double(perHouse[all[i].scan]), i});
    }
    std::stable_sort(order.begin(), order.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<bool> inA(all.size(), false);
    size_t taken = 0;
    for (const auto& [position, i] : order) {
      if (taken >= target) break;
      inA[i] = true;
      taken += all[i].instructions.size();
    }
    for (size_t i = 0; i < all.size(); ++i) (inA[i] ? a : b).add(all[i]);
    return {std::move(a), std::move(b)};
  }
  std::vector<size_t> order(tasks.episodes().size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t i = 0; i < order.size(); ++i) {
    const Episode& e = tasks.episodes()[order[i]];
    R2RTask t = tasks.task(e);
    t.pathId = t.pathId + "_" + std::to_string(e.instruction);
    t.instructions = {tasks.instruction(e)};
    (i < target ? a : b).add(std::move(t));
  }
  return {std::move(a), std::move(b)};
}

std::string interactionToJson(const InteractionRecord& r) {
  json states = json::array();
  for (const auto& s : r.states) states.push_back({{"viewpoint", s.viewpoint}, {"heading", s.heading}, {"elevation", s.elevation}});
  json questions = json::array();
  for (const auto& q : r.questions) {
    json j = {{"step", q.step}, {"viewpoint", q.viewpoint}, {"heading", q.heading}, {"answer", q.answer}};
    if (q.answerLabel >= 0) j["answer_label"] = q.answerLabel;
    if (!q.snapshot.empty()) j["snapshot"] = q.snapshot;
    if (q.answerSeconds >= 0) j["answer_seconds"] = q.answerSeconds;
    if (q.dontKnow) j["dont_know"] = true;
    questions.push_back(std::move(j));
  }
  json j = {{"instr_id", r.instrId}, {"scan", r.scan}, {"instruction", r.instruction},
            {"states", std::move(states)}, {"questions", std::move(questions)}};
  if (!r.policy.empty()) j["policy"] = r.policy;
  if (r.reachedGoal) j["reached_goal"] = *r.reachedGoal;
  if (!r.answeredBy.empty()) j["answered_by"] = r.answeredBy;
  if (!r.session.empty()) j["session"] = r.session;
  return j.dump();
}

namespace {

const json& need(const json& o, const char* key, const std::string& source, const std::string& where) {
  auto it = o.find(key);
  if (it == o.end()) throw FormatError(source, where, std::string("missing key '") + key + "'");
  return *it;
}

std::string needString(const json& o, const char* key, const std::string& source, const std::string& where) {
  const json& v = need(o, key, source, where);
  if (!v.is_string()) throw FormatError(source, where, std::string("key '") + key + "': expected a string, got " + v.type_name());
  return v.get<std::string>();
}

double needNumber(const json& o, const char* key, const std::string& source, const std::string& where) {
  const json& v = need(o, key, source, where);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw FormatError(source, where, std::string("key '") + key + "': expected a finite number, got " + v.dump());
  }
  return v.get<double>();
}

}  // namespace

std::vector<InteractionRecord> parseInteractionLog(const std::string& text, const std::string& source) {
  std::vector<InteractionRecord> out;
  std::istringstream in(text);
  std::string line;
  for (size_t n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = "line " + std::to_string(n);
    const json j = parseJson(line, source + ":" + std::to_string(n));
    if (!j.is_object()) throw FormatError(source, where, std::string("expected an object, got ") + j.type_name());
    InteractionRecord r;
    r.instrId = needString(j, "instr_id", source, where);
    const std::string at = where + " (" + r.instrId + ")";
    r.scan = needString(j, "scan", source, at);
    r.instruction = needString(j, "instruction", source, at);
    if (j.contains("policy")) r.policy = needString(j, "policy", source, at);
    if (j.contains("answered_by")) r.answeredBy = needString(j, "answered_by", source, at);
    if (j.contains("session")) r.session = needString(j, "session", source, at);
    const json& states = need(j, "states", source, at);
    if (!states.is_array() || states.empty()) throw FormatError(source, at, "key 'states': expected a non-empty array");
    for (size_t k = 0; k < states.size(); ++k) {
      const std::string sw = at + " states[" + std::to_string(k) + "]";
      if (!states[k].is_object()) throw FormatError(source, sw, "expected an object");
      r.states.push_back({needString(states[k], "viewpoint", source, sw), needNumber(states[k], "heading", source, sw),
                          states[k].contains("elevation") ? needNumber(states[k], "elevation", source, sw) : 0.0});
    }
    if (j.contains("questions")) {
      const json& qs = j["questions"];
      if (!qs.is_array()) throw FormatError(source, at, "key 'questions': expected an array");
      for (size_t k = 0; k < qs.size(); ++k) {
        const std::string qw = at + " questions[" + std::to_string(k) + "]";
        if (!qs[k].is_object()) throw FormatError(source, qw, "expected an object");
        InteractionQuestion q;
        const json& step = need(qs[k], "step", source, qw);
        if (!isIntegerIn(step, 0, int64_t(r.states.size()) - 1)) {
          throw FormatError(source, qw, "key 'step': expected an index into 'states', got " + step.dump());
        }
        q.step = step.get<int>();
        q.viewpoint = needString(qs[k], "viewpoint", source, qw);
        if (q.viewpoint != r.states[size_t(q.step)].viewpoint) {
          throw FormatError(source, qw, "viewpoint '" + q.viewpoint + "' is not states[" + std::to_string(q.step) + "]");
        }
        q.heading = qs[k].contains("heading") ? needNumber(qs[k], "heading", source, qw) : r.states[size_t(q.step)].heading;
        q.answer = needString(qs[k], "answer", source, qw);
        if (qs[k].contains("answer_label")) q.answerLabel = int(needNumber(qs[k], "answer_label", source, qw));
        if (qs[k].contains("snapshot")) q.snapshot = needString(qs[k], "snapshot", source, qw);
        if (qs[k].contains("answer_seconds")) q.answerSeconds = needNumber(qs[k], "answer_seconds", source, qw);
        if (qs[k].contains("dont_know")) {
          if (!qs[k]["dont_know"].is_boolean()) throw FormatError(source, qw, "key 'dont_know': expected true or false");
          q.dontKnow = qs[k]["dont_know"].get<bool>();
        }
        r.questions.push_back(std::move(q));
      }
    }
    if (j.contains("reached_goal")) {
      if (!j["reached_goal"].is_boolean()) throw FormatError(source, at, "key 'reached_goal': expected true or false");
      r.reachedGoal = j["reached_goal"].get<bool>();
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<InteractionRecord> readInteractionLog(const std::string& path) {
  return parseInteractionLog(readFile(path), path);
}

void writeInteractionLog(const std::string& path, const std::vector<InteractionRecord>& records) {
  std::string text;
  for (const auto& r : records) text += interactionToJson(r) + "\n";
  writeFileAtomic(path, text);
}

TaskSet augmentedTasks(const std::vector<InteractionRecord>& log, size_t limit, const navgraph::NavGraphSet* graphs) {
  TaskSet out;
  size_t n = 0;
  std::unordered_map<std::string, int> seen;
  for (const auto& r : log) {
    if (limit > 0 && n >= limit) break;
    if (r.reachedGoal && !*r.reachedGoal) continue;
    R2RTask t;
    const int repeat = seen[r.instrId]++;  // an episode logged again (another policy or person)
    t.pathId = repeat == 0 ? r.instrId : r.instrId + "_r" + std::to_string(repeat);
    t.scan = r.scan;
    t.heading = r.states.front().heading;
    for (const auto& s : r.states) {
      if (t.path.empty() || t.path.back() != s.viewpoint) t.path.push_back(s.viewpoint);
    }
    if (t.path.size() < 2) continue;
    if (graphs) {
      const navgraph::NavGraph& g = graphs->get(r.scan);
      for (size_t k = 0; k + 1 < t.path.size(); ++k) {
        const int i = g.index(t.path[k]), j = g.index(t.path[k + 1]);
        if (!g.unobstructed(i, j)) {
          throw FormatError("interaction log", r.instrId,
                            "step " + t.path[k] + " -> " + t.path[k + 1] + " is not an edge of scan " + r.scan);
        }
      }
    }
    t.instructions = {r.instruction};
    out.add(std::move(t));
    ++n;
  }
  return out;
}

TaskSet samplePaths(const navgraph::NavGraphSet& graphs, const std::vector<std::string>& scans, const PathSampleOptions& o,
                    const TaskSet& excluded) {
  if (scans.empty()) throw InvalidArgument("path sampling: no scans given");
  struct ScanState {
    const navgraph::NavGraph* graph;
    std::vector<int> starts;
    std::set<std::pair<int, int>> used;  // sampled or excluded pairs
    bool exhausted = false;
  };
  std::vector<ScanState> states;
  std::unordered_map<std::string, size_t> byScan;
  for (const auto& scan : scans) {
    if (byScan.count(scan)) continue;
    ScanState st{&graphs.get(scan), {}, {}};
    for (const auto& v : st.graph->viewpoints()) {
      if (v.included) st.starts.push_back(v.index);
    }
    if (st.starts.empty()) st.exhausted = true;
    byScan[scan] = states.size();
    states.push_back(std::move(st));
  }
  for (const auto& t : excluded.tasks()) {
    const auto it = byScan.find(t.scan);
    if (it == byScan.end() || t.path.size() < 2) continue;
    ScanState& st = states[it->second];
    const int a = st.graph->index(t.path.front()), b = st.graph->index(t.path.back());
    st.used.insert({a, b});
    st.used.insert({b, a});
  }
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> heading(0.0, 2 * navgraph::kPi);
  TaskSet out;
  size_t turn = 0;
  size_t live = size_t(std::count_if(states.begin(), states.end(), [](const ScanState& s) { return !s.exhausted; }));
  while (out.tasks().size() < o.count && live > 0) {
    ScanState& st = states[turn++ % states.size()];
    if (st.exhausted) continue;
    // A scan is exhausted after 50 draws in a row without a new pair.
    std::pair<int, int> p{-1, -1};
    for (int attempt = 0; attempt < 50 && p.first < 0; ++attempt) {
      p = drawShortestPath(*st.graph, st.starts, o.limits, st.used, rng);
    }
    if (p.first < 0) {
      st.exhausted = true;
      --live;
      continue;
    }
    st.used.insert(p);
    R2RTask t;
    t.pathId = "pre_" + std::to_string(out.tasks().size() + 1);
    t.scan = st.graph->scan();
    for (int v : st.graph->shortestPath(p.first, p.second)) t.path.push_back(st.graph->viewpoint(v).id);
    t.heading = std::round(heading(rng) * 1000.0) / 1000.0;
    t.distance = std::round(st.graph->distance(p.first, p.second) * 100.0) / 100.0;
    out.add(std::move(t));
  }
  if (out.tasks().size() < o.count) {
    std::string names;
    for (const auto& s : states) names += (names.empty() ? "" : ", ") + s.graph->scan();
    throw InvalidArgument("path sampling: scans " + names + " hold only " + std::to_string(out.tasks().size()) +
                          " new paths of " + std::to_string(o.limits.minEdges) + " to " +
                          std::to_string(o.limits.maxEdges) + " edges, " + std::to_string(o.count) + " asked");
  }
  return out;
}

}  // namespace justask::tasks
