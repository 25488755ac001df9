#include "justask/core/progress.h"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace justask {

namespace {
bool g_quiet = false;
std::function<void()> g_tick;
}  // namespace

QuietProgressBars::QuietProgressBars(std::function<void()> tick) : savedQuiet_(g_quiet), savedTick_(std::move(g_tick)) {
  g_quiet = true;
  g_tick = std::move(tick);
}

QuietProgressBars::~QuietProgressBars() {
  g_quiet = savedQuiet_;
  g_tick = std::move(savedTick_);
}

ProgressBar::ProgressBar(std::string label, size_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled && !g_quiet), quiet_(g_quiet), tty_(::isatty(2) != 0) {}

ProgressBar::~ProgressBar() {
  if (!finished_) finish();
}

void ProgressBar::update(size_t done) {
  done_ = done;
  if (quiet_ && g_tick) g_tick();
  if (!enabled_) return;
  const double now = clock_.seconds();
  if (tty_) {
    if (now - lastDraw_ >= 0.1) {
      lastDraw_ = now;
      draw(false);
    }
    return;
  }
  const int decile = total_ ? int(10 * done_ / total_) : 10;
  if (decile != lastDecile_) {
    lastDecile_ = decile;
    draw(false);
  }
}

void ProgressBar::resumeAt(size_t done) {
  resumed_ = done;
  update(done);
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  if (enabled_) draw(true);
}

void ProgressBar::draw(bool final) {
  const double t = clock_.seconds();
  const double frac = total_ ? std::min(1.0, double(done_) / double(total_)) : 1.0;
  const int width = 30;
  const int fill = int(frac * width + 0.5);
  std::string bar(size_t(fill), '#');
  bar += std::string(size_t(width - fill), '.');
  const double rate = t > 0 ? double(done_ - std::min(resumed_, done_)) / t : 0.0;
  const double eta = rate > 0 ? double(total_ - std::min(done_, total_)) / rate : 0.0;
  std::fprintf(stderr, "%s%s [%s] %zu/%zu  %.1f/s  %s %.0fs%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), done_, total_, rate, final ? "took" : "ETA", final ? t : eta,
               (tty_ && !final) ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace justask
