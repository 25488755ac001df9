#pragma once
// The common output of every `justask bench ...` command: a printed table and,
// optionally, the same figures as JSON.

#include <ostream>
#include <string>
#include <vector>

namespace justask {

/// One measured figure.
struct BenchFigure {
  std::string name;   ///< what was measured, e.g. "steps/s batch 1"
  double value = 0;   ///< the figure
  std::string unit;   ///< e.g. "steps/s", "ms"
  std::string note;   ///< how it was measured, free text
};

/// Collects the figures of one benchmark run.
class BenchReport {
 public:
  explicit BenchReport(std::string bench) : bench_(std::move(bench)) {}
  void add(std::string name, double value, std::string unit, std::string note = "");
  /// Adds a setting that describes the run (data folder, seed, threads...).
  void setting(std::string key, std::string value);
  const std::vector<BenchFigure>& figures() const { return figures_; }
  /// Aligned table with the machine's description.
  void print(std::ostream& out) const;
  /// JSON {"bench", "machine", "settings", "figures": [{name, value, unit, note}]}, atomically.
  void writeJson(const std::string& path) const;

 private:
  std::string bench_;
  std::vector<BenchFigure> figures_;
  std::vector<std::pair<std::string, std::string>> settings_;
};

/// A short description of this machine: CPU model and core count.
std::string machineDescription();

}  // namespace justask
