#include "justask/core/bench_table.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "justask/core/file_util.h"

namespace justask {

void BenchReport::add(std::string name, double value, std::string unit, std::string note) {
  figures_.push_back({std::move(name), value, std::move(unit), std::move(note)});
}

void BenchReport::setting(std::string key, std::string value) {
  settings_.emplace_back(std::move(key), std::move(value));
}

namespace {
std::string formatValue(double v) {
  char buf[64];
  if (v >= 1000) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else if (v >= 10) {
    std::snprintf(buf, sizeof buf, "%.1f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.3f", v);
  }
  return buf;
}
}  // namespace

void BenchReport::print(std::ostream& out) const {
  out << "bench " << bench_ << " on " << machineDescription() << "\n";
  for (const auto& [k, v] : settings_) out << "  " << k << ": " << v << "\n";
  size_t wName = 6, wValue = 5, wUnit = 4;
  for (const auto& f : figures_) {
    wName = std::max(wName, f.name.size());
    wValue = std::max(wValue, formatValue(f.value).size());
    wUnit = std::max(wUnit, f.unit.size());
  }
  auto row = [&](const std::string& a, const std::string& b, const std::string& c,
                 const std::string& d) {
    out << "| " << std::left << std::setw(int(wName)) << a << " | " << std::right
        << std::setw(int(wValue)) << b << " | " << std::left << std::setw(int(wUnit)) << c
        << " | " << d << "\n";
  };
  row("figure", "value", "unit", "note");
  out << "|" << std::string(wName + 2, '-') << "|" << std::string(wValue + 2, '-') << "|"
      << std::string(wUnit + 2, '-') << "|------\n";
  for (const auto& f : figures_) row(f.name, formatValue(f.value), f.unit, f.note);
}

void BenchReport::writeJson(const std::string& path) const {
  nlohmann::json j;
  j["bench"] = bench_;
  j["machine"] = machineDescription();
  nlohmann::json settings = nlohmann::json::object();
  for (const auto& [k, v] : settings_) settings[k] = v;
  j["settings"] = settings;
  j["figures"] = nlohmann::json::array();
  for (const auto& f : figures_) {
    j["figures"].push_back({{"name", f.name}, {"value", f.value}, {"unit", f.unit},
                            {"note", f.note}});
  }
  writeFileAtomic(path, j.dump(2) + "\n");
}

std::string machineDescription() {
  std::string model = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      auto pos = line.find(':');
      if (pos != std::string::npos) model = line.substr(pos + 2);
      break;
    }
  }
  std::ostringstream ss;
  ss << model << ", " << std::thread::hardware_concurrency() << " cores";
  return ss.str();
}

}  // namespace justask
