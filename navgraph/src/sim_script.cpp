#include "justask/navgraph/sim_script.h"

#include <cstdio>
#include <cstdlib>
#include <limits>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/json_util.h"
#include "justask/navgraph/simulator.h"

namespace justask::navgraph {

using nlohmann::json;

namespace {

// Shortest text that reads back to the same double (full double precision).
void appendDouble(std::string& out, double v) {
  char buf[32];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  out += buf;
}

void appendString(std::string& out, const std::string& s) { out += json(s).dump(); }

std::string stateLine(const SimState& s) {
  std::string line = "{\"scan\":";
  appendString(line, s.scanId());
  line += ",\"viewpoint\":";
  appendString(line, s.location->id);
  line += ",\"heading\":";
  appendDouble(line, s.heading);
  line += ",\"elevation\":";
  appendDouble(line, s.elevation);
  line += ",\"viewIndex\":" + std::to_string(s.viewIndex) + ",\"step\":" + std::to_string(s.step);
  line += ",\"navigable\":[";
  for (size_t k = 0; k < s.navigableLocations.size(); ++k) {
    const auto& n = s.navigableLocations[k];
    if (k) line += ",";
    line += "{\"id\":";
    appendString(line, n.id());
    line += ",\"rel_heading\":";
    appendDouble(line, n.relHeading);
    line += ",\"rel_elevation\":";
    appendDouble(line, n.relElevation);
    line += ",\"rel_distance\":";
    appendDouble(line, n.relDistance);
    line += "}";
  }
  line += "]}\n";
  return line;
}

double numberField(const json& obj, const char* key, double fallback, const std::string& source,
                   const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  if (!it->is_number()) {
    throw FormatError(source, where, std::string("key '") + key + "': expected a number, got " + it->type_name());
  }
  return it->get<double>();
}

std::string stringField(const json& obj, const char* key, const std::string& source, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end()) throw FormatError(source, where, std::string("missing key '") + key + "'");
  if (!it->is_string()) {
    throw FormatError(source, where, std::string("key '") + key + "': expected a string, got " + it->type_name());
  }
  return it->get<std::string>();
}

}  // namespace

size_t runSimScript(std::shared_ptr<const NavGraphSet> graphs, std::istream& script,
                    const std::string& source, std::ostream& out, const CameraConfig& camera) {
  SimulatorConfig discreteCfg, continuousCfg;
  discreteCfg.camera = continuousCfg.camera = camera;
  discreteCfg.discretized = true;
  continuousCfg.discretized = false;
  Simulator discrete(graphs, discreteCfg), continuous(graphs, continuousCfg);
  std::string text;
  size_t lineNo = 0, printed = 0;
  while (std::getline(script, text)) {
    ++lineNo;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = "line " + std::to_string(lineNo);
    json ep;
    try {
      ep = json::parse(text);
    } catch (const json::exception& e) {
      throw FormatError(source, where, std::string("malformed JSON: ") + e.what());
    }
    if (!ep.is_object()) throw FormatError(source, where, std::string("expected an object, got ") + ep.type_name());
    const std::string mode = ep.contains("mode") ? stringField(ep, "mode", source, where) : "discrete";
    if (mode != "discrete" && mode != "continuous") {
      throw FormatError(source, where, "key 'mode': expected \"discrete\" or \"continuous\", got \"" + mode + "\"");
    }
    Simulator& sim = mode == "discrete" ? discrete : continuous;
    const std::string scan = stringField(ep, "scan", source, where);
    const std::string vp = stringField(ep, "viewpoint", source, where);
    const double heading = numberField(ep, "heading", 0.0, source, where);
    const double elevation = numberField(ep, "elevation", 0.0, source, where);
    try {
      sim.newEpisode({scan}, {vp}, {heading}, {elevation});
    } catch (const InvalidArgument& e) {
      throw FormatError(source, where, e.what());
    }
    out << stateLine(sim.getState()[0]);
    ++printed;
    auto actions = ep.find("actions");
    if (actions == ep.end()) continue;
    if (!actions->is_array()) throw FormatError(source, where, "key 'actions': expected an array");
    for (size_t k = 0; k < actions->size(); ++k) {
      const json& a = (*actions)[k];
      const std::string at = where + ", action " + std::to_string(k);
      if (!a.is_object()) throw FormatError(source, at, "expected an object");
      int index = 0;
      if (auto it = a.find("index"); it != a.end()) {
        if (!isIntegerIn(*it, std::numeric_limits<int>::min(), std::numeric_limits<int>::max())) {
          throw FormatError(source, at, "key 'index': expected an integer, got " + it->dump());
        }
        index = it->get<int>();
      }
      const double dh = numberField(a, "heading", 0.0, source, at);
      const double de = numberField(a, "elevation", 0.0, source, at);
      try {
        sim.makeAction(0, index, dh, de);
      } catch (const InvalidArgument& e) {
        throw FormatError(source, at, e.what());
      }
      out << stateLine(sim.getState()[0]);
      ++printed;
    }
  }
  out.flush();
  return printed;
}

}  // namespace justask::navgraph
