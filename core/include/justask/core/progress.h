#pragma once
// A progress bar with ETA on stderr for long jobs.

#include <cstddef>
#include <functional>
#include <string>

#include "justask/core/timer.h"

namespace justask {

/// Draws "label [#####.....] done/total  rate/s  ETA" on stderr. Redraws in place on a
/// terminal (at most 10 times a second); elsewhere prints a line every 10%.
class ProgressBar {
 public:
  ProgressBar(std::string label, size_t total, bool enabled = true);
  ~ProgressBar();
  /// Sets the number of finished items.
  void update(size_t done);
  /// Sets the items a resumed job finished in an earlier run: shown in the count, left out
  /// of the rate and the ETA.
  void resumeAt(size_t done);
  /// Draws the final state and ends the line.
  void finish();

 private:
  void draw(bool final);
  std::string label_;
  size_t total_;
  size_t done_ = 0;
  size_t resumed_ = 0;
  bool enabled_;
  bool quiet_;
  bool tty_;
  bool finished_ = false;
  int lastDecile_ = -1;
  double lastDraw_ = -1;
  Stopwatch clock_;
};

/// For its lifetime the progress bars made in this process draw nothing, and each of their
/// updates calls `tick` (may be empty): a job that runs whole runs on several ranks draws one bar
/// of its own on rank 0 instead of every run's bars on every rank (spreadOverRanks).
class QuietProgressBars {
 public:
  explicit QuietProgressBars(std::function<void()> tick);
  ~QuietProgressBars();
  QuietProgressBars(const QuietProgressBars&) = delete;
  QuietProgressBars& operator=(const QuietProgressBars&) = delete;

 private:
  bool savedQuiet_;
  std::function<void()> savedTick_;
};

}  // namespace justask
