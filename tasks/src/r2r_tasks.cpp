#include "justask/tasks/r2r_tasks.h"

#include <unordered_set>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"

namespace justask::tasks {

using nlohmann::json;

namespace {

std::string entryName(size_t i, const std::string& pathId) {
  std::string w = "entry " + std::to_string(i);
  if (!pathId.empty()) w += " (path_id " + pathId + ")";
  return w;
}

}  // namespace

TaskSet TaskSet::load(const std::string& path, const navgraph::NavGraphSet* graphs) {
  return parse(readFile(path), path, graphs);
}

TaskSet TaskSet::parse(const std::string& text, const std::string& source, const navgraph::NavGraphSet* graphs) {
  const json root = parseJson(text, source);
  if (!root.is_array()) {
    throw FormatError(source, "top level", std::string("expected an array of tasks, got ") + root.type_name());
  }
  TaskSet set;
  std::unordered_set<std::string> pathIds;
  for (size_t i = 0; i < root.size(); ++i) {
    const json& item = root[i];
    if (!item.is_object()) {
      throw FormatError(source, entryName(i, ""), std::string("expected an object, got ") + item.type_name());
    }
    R2RTask t;
    auto pid = item.find("path_id");
    if (pid == item.end()) throw FormatError(source, entryName(i, ""), "missing key 'path_id'");
    if (pid->is_number_integer()) {
      t.pathId = std::to_string(pid->get<long long>());
    } else if (pid->is_string()) {
      t.pathId = pid->get<std::string>();
    } else {
      throw FormatError(source, entryName(i, ""),
                        std::string("key 'path_id': expected an integer or a string, got ") + pid->type_name());
    }
    const std::string where = entryName(i, t.pathId);
    auto need = [&](const char* key) -> const json& {
      auto it = item.find(key);
      if (it == item.end()) throw FormatError(source, where, std::string("missing key '") + key + "'");
      return *it;
    };
    const json& scan = need("scan");
    if (!scan.is_string()) throw FormatError(source, where, std::string("key 'scan': expected a string, got ") + scan.type_name());
    t.scan = scan.get<std::string>();
    const json& heading = need("heading");
    if (!heading.is_number()) throw FormatError(source, where, std::string("key 'heading': expected a number, got ") + heading.type_name());
    t.heading = heading.get<double>();
    if (!std::isfinite(t.heading)) throw FormatError(source, where, "key 'heading': not finite");
    const json& path = need("path");
    if (!path.is_array() || path.empty()) {
      throw FormatError(source, where, "key 'path': expected a non-empty array of viewpoint ids");
    }
    for (size_t k = 0; k < path.size(); ++k) {
      if (!path[k].is_string()) {
        throw FormatError(source, where, "key 'path' entry " + std::to_string(k) +
                                             ": expected a string, got " + path[k].type_name());
      }
      t.path.push_back(path[k].get<std::string>());
    }
    const json& instr = need("instructions");
    if (!instr.is_array()) throw FormatError(source, where, std::string("key 'instructions': expected an array of strings, got ") + instr.type_name());
    for (size_t k = 0; k < instr.size(); ++k) {
      if (!instr[k].is_string()) {
        throw FormatError(source, where, "key 'instructions' entry " + std::to_string(k) +
                                             ": expected a string, got " + instr[k].type_name());
      }
      t.instructions.push_back(instr[k].get<std::string>());
    }
    if (auto d = item.find("distance"); d != item.end()) {
      if (!d->is_number()) throw FormatError(source, where, std::string("key 'distance': expected a number, got ") + d->type_name());
      t.distance = d->get<double>();
    }
    if (graphs) {
      const int s = graphs->find(t.scan);
      if (s < 0) throw FormatError(source, where, "key 'scan': unknown scan '" + t.scan + "' (not in " + graphs->source() + ")");
      const navgraph::NavGraph& g = graphs->at(s);
      for (size_t k = 0; k < t.path.size(); ++k) {
        const int v = g.find(t.path[k]);
        if (v < 0) {
          throw FormatError(source, where, "key 'path' entry " + std::to_string(k) +
                                               ": unknown viewpoint '" + t.path[k] + "' in scan '" + t.scan + "'");
        }
        if (!g.viewpoint(v).included) {
          throw FormatError(source, where, "key 'path' entry " + std::to_string(k) + ": viewpoint '" +
                                               t.path[k] + "' is excluded from the graph of scan '" + t.scan + "'");
        }
      }
      // A goal the start cannot reach would score as a null distance: refuse it here.
      if (!std::isfinite(g.distance(g.find(t.path.front()), g.find(t.path.back())))) {
        throw FormatError(source, where, "key 'path': the goal '" + t.path.back() + "' cannot be reached from the start '" +
                                             t.path.front() + "' in the graph of scan '" + t.scan + "'");
      }
    }
    if (!pathIds.insert(t.pathId).second) {
      throw FormatError(source, where, "duplicate path_id " + t.pathId);
    }
    set.add(std::move(t));
  }
  return set;
}

void TaskSet::add(R2RTask task) {
  const size_t ti = tasks_.size();
  for (size_t k = 0; k < task.instructions.size(); ++k) {
    Episode e{task.pathId + "_" + std::to_string(k), ti, int(k)};
    byInstrId_[e.instrId] = episodes_.size();
    episodes_.push_back(std::move(e));
  }
  tasks_.push_back(std::move(task));
}

const Episode* TaskSet::find(const std::string& instrId) const {
  auto it = byInstrId_.find(instrId);
  return it == byInstrId_.end() ? nullptr : &episodes_[it->second];
}

std::vector<std::string> TaskSet::allInstructions() const {
  std::vector<std::string> out;
  for (const auto& t : tasks_) out.insert(out.end(), t.instructions.begin(), t.instructions.end());
  return out;
}

std::vector<std::string> TaskSet::scans() const {
  std::vector<std::string> out;
  std::unordered_set<std::string> seen;
  for (const auto& t : tasks_) {
    if (seen.insert(t.scan).second) out.push_back(t.scan);
  }
  return out;
}

void TaskSet::save(const std::string& path) const {
  json root = json::array();
  for (const auto& t : tasks_) {
    json item;
    if (!std::isnan(t.distance)) item["distance"] = t.distance;
    item["scan"] = t.scan;
    // Numeric path ids stay numbers, as in the published files.
    const bool numeric = !t.pathId.empty() && t.pathId.find_first_not_of("0123456789") == std::string::npos &&
                         t.pathId.size() < 19;
    if (numeric) {
      item["path_id"] = std::stoll(t.pathId);
    } else {
      item["path_id"] = t.pathId;
    }
    item["path"] = t.path;
    item["heading"] = t.heading;
    item["instructions"] = t.instructions;
    root.push_back(std::move(item));
  }
  writeFileAtomic(path, root.dump(2) + "\n");
}

}  // namespace justask::tasks
