#include "justask/tasks/trajectory.h"

#include <cmath>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"

namespace justask::tasks {

using nlohmann::json;

namespace {

double readAngle(const json& v, const std::string& source, const std::string& where, size_t k,
                 const char* what) {
  if (!v.is_number()) {
    throw FormatError(source, where, "trajectory entry " + std::to_string(k) + ": " + what +
                                         " must be a number, got " + v.type_name());
  }
  const double x = v.get<double>();
  if (!std::isfinite(x)) {
    throw FormatError(source, where, "trajectory entry " + std::to_string(k) + ": " + what + " not finite");
  }
  return x;
}

}  // namespace

std::vector<Trajectory> parseTrajectories(const std::string& text, const std::string& source) {
  const json root = parseJson(text, source);
  if (!root.is_array()) {
    throw FormatError(source, "top level", std::string("expected an array of trajectories, got ") + root.type_name());
  }
  std::vector<Trajectory> out;
  std::unordered_set<std::string> seen;
  for (size_t i = 0; i < root.size(); ++i) {
    const json& item = root[i];
    std::string where = "entry " + std::to_string(i);
    if (!item.is_object()) throw FormatError(source, where, std::string("expected an object, got ") + item.type_name());
    Trajectory t;
    auto id = item.find("instr_id");
    if (id == item.end() || !id->is_string()) {
      throw FormatError(source, where, "key 'instr_id': expected a string");
    }
    t.instrId = id->get<std::string>();
    where += " (instr_id " + t.instrId + ")";
    if (!seen.insert(t.instrId).second) throw FormatError(source, where, "duplicate instr_id");
    auto traj = item.find("trajectory");
    if (traj == item.end() || !traj->is_array() || traj->empty()) {
      throw FormatError(source, where, "key 'trajectory': expected a non-empty array of [viewpoint, heading, elevation]");
    }
    for (size_t k = 0; k < traj->size(); ++k) {
      const json& e = (*traj)[k];
      TrajectoryPoint p;
      if (e.is_string()) {
        p.viewpoint = e.get<std::string>();
      } else if (e.is_array() && !e.empty() && e.size() <= 3 && e[0].is_string()) {
        p.viewpoint = e[0].get<std::string>();
        if (e.size() > 1) p.heading = readAngle(e[1], source, where, k, "heading");
        if (e.size() > 2) p.elevation = readAngle(e[2], source, where, k, "elevation");
      } else {
        throw FormatError(source, where, "trajectory entry " + std::to_string(k) +
                                             ": expected [viewpoint, heading, elevation]");
      }
      t.path.push_back(std::move(p));
    }
    if (auto asks = item.find("asks"); asks != item.end()) {
      if (!asks->is_array()) throw FormatError(source, where, "key 'asks': expected an array");
      for (size_t k = 0; k < asks->size(); ++k) {
        const json& a = (*asks)[k];
        const std::string at = "ask " + std::to_string(k);
        if (!a.is_object()) throw FormatError(source, where, at + ": expected an object");
        AskEvent ev;
        auto step = a.find("step");
        if (step == a.end() || !step->is_number_integer()) {
          throw FormatError(source, where, at + ": key 'step': expected an integer");
        }
        const long long s = step->get<long long>();
        if (s < 0 || size_t(s) >= t.path.size()) {
          throw FormatError(source, where, at + ": step " + std::to_string(s) +
                                               " outside the trajectory (0.." + std::to_string(t.path.size() - 1) + ")");
        }
        ev.step = int(s);
        if (auto vp = a.find("viewpoint"); vp != a.end()) {
          if (!vp->is_string()) throw FormatError(source, where, at + ": key 'viewpoint': expected a string");
          ev.viewpoint = vp->get<std::string>();
          if (ev.viewpoint != t.path[size_t(s)].viewpoint) {
            throw FormatError(source, where, at + ": viewpoint '" + ev.viewpoint + "' is not trajectory entry " +
                                                 std::to_string(s) + " ('" + t.path[size_t(s)].viewpoint + "')");
          }
        } else {
          ev.viewpoint = t.path[size_t(s)].viewpoint;
        }
        if (auto ans = a.find("answer"); ans != a.end()) {
          if (!ans->is_string()) throw FormatError(source, where, at + ": key 'answer': expected a string");
          ev.answer = ans->get<std::string>();
        }
        t.asks.push_back(std::move(ev));
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<Trajectory> readTrajectories(const std::string& path) {
  return parseTrajectories(readFile(path), path);
}

std::string trajectoriesToJson(const std::vector<Trajectory>& trajectories) {
  json root = json::array();
  for (const auto& t : trajectories) {
    json item;
    item["instr_id"] = t.instrId;
    json path = json::array();
    for (const auto& p : t.path) path.push_back({p.viewpoint, p.heading, p.elevation});
    item["trajectory"] = std::move(path);
    if (!t.asks.empty()) {
      json asks = json::array();
      for (const auto& a : t.asks) {
        json ev = {{"step", a.step}, {"viewpoint", a.viewpoint}};
        if (!a.answer.empty()) ev["answer"] = a.answer;
        asks.push_back(std::move(ev));
      }
      item["asks"] = std::move(asks);
    }
    root.push_back(std::move(item));
  }
  return root.dump() + "\n";
}

void writeTrajectories(const std::string& path, const std::vector<Trajectory>& trajectories) {
  writeFileAtomic(path, trajectoriesToJson(trajectories));
}

}  // namespace justask::tasks
