#include "furniture_planner.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

WalkGrid::WalkGrid(const RoomSpace& room)
    : room_(room), r_(room.robotRadius) {
  const Rect& in = room.interior;
  nx_ = std::max(1, int(std::ceil((in.x1 - in.x0) / kCell)));
  ny_ = std::max(1, int(std::ceil((in.y1 - in.y0) / kCell)));
  blocked_.assign(size_t(nx_ * ny_), 0);
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const float px = cx(i), py = cy(j);
      bool keep = false;
      for (const auto& k : room.keepClear) keep = keep || (px >= k.x0 && px <= k.x1 && py >= k.y0 && py <= k.y1);
      const bool nearWall = px - in.x0 < r_ || in.x1 - px < r_ || py - in.y0 < r_ || in.y1 - py < r_;
      if (nearWall && !keep) blocked_[size_t(j * nx_ + i)] = 1;
    }
  }
  for (const auto& k : room.keepClear) {
    std::vector<int> cells;
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        if (cx(i) >= k.x0 && cx(i) <= k.x1 && cy(j) >= k.y0 && cy(j) <= k.y1) cells.push_back(j * nx_ + i);
      }
    }
    seeds_.push_back(cells);
  }
  const Stats s = stats(blocked_);
  strayStart_ = s.stray;
  mainStart_ = s.main;
}

bool WalkGrid::allows(const Rect& foot) const {
  std::vector<uint8_t> b = blocked_;
  mark(b, foot);
  const Stats s = stats(b);
  return s.ok && s.stray <= strayStart_ + 6 && s.main * 10 >= mainStart_ * 3;
}

void WalkGrid::mark(std::vector<uint8_t>& b, const Rect& f) const {
  const int i0 = std::max(0, int(std::floor((f.x0 - r_ - room_.interior.x0) / kCell)));
  const int i1 = std::min(nx_ - 1, int(std::ceil((f.x1 + r_ - room_.interior.x0) / kCell)));
  const int j0 = std::max(0, int(std::floor((f.y0 - r_ - room_.interior.y0) / kCell)));
  const int j1 = std::min(ny_ - 1, int(std::ceil((f.y1 + r_ - room_.interior.y0) / kCell)));
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const float dx = std::max({f.x0 - cx(i), 0.0f, cx(i) - f.x1});
      const float dy = std::max({f.y0 - cy(j), 0.0f, cy(j) - f.y1});
      if (dx * dx + dy * dy < r_ * r_) b[size_t(j * nx_ + i)] = 1;
    }
  }
}

WalkGrid::Stats WalkGrid::stats(const std::vector<uint8_t>& b) const {
  std::vector<int> label(b.size(), -1), sizes, queue;
  for (size_t start = 0; start < b.size(); ++start) {
    if (b[start] || label[start] >= 0) continue;
    const int id = int(sizes.size());
    int count = 0;
    queue.assign(1, int(start));
    label[start] = id;
    while (!queue.empty()) {
      const int c = queue.back();
      queue.pop_back();
      ++count;
      const int i = c % nx_, j = c / nx_;
      const int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[1] < 0 || n[0] >= nx_ || n[1] >= ny_) continue;
        const size_t k = size_t(n[1] * nx_ + n[0]);
        if (!b[k] && label[k] < 0) {
          label[k] = id;
          queue.push_back(int(k));
        }
      }
    }
    sizes.push_back(count);
  }
  Stats s;
  if (sizes.empty()) return s;
  // The main component: the one the keepClear areas are in (else the largest).
  int mainId = -1;
  for (const auto& cells : seeds_) {
    for (int c : cells) {
      if (label[size_t(c)] < 0) continue;
      if (mainId < 0) mainId = label[size_t(c)];
      break;
    }
  }
  if (mainId < 0) mainId = int(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (const auto& cells : seeds_) {
    bool reached = false, any = false;
    for (int c : cells) {
      any = any || label[size_t(c)] >= 0;
      reached = reached || label[size_t(c)] == mainId;
    }
    if (any && !reached) s.ok = false;
  }
  s.main = sizes[size_t(mainId)];
  for (size_t k = 0; k < sizes.size(); ++k) {
    if (int(k) != mainId) s.stray += sizes[k];
  }
  return s;
}

FurniturePlanner::FurniturePlanner(const RoomSpace& room)
    : room_(room), walk_(room) {
  for (const auto& r : room.wallOpenings) addOpening(r, false);
  for (const auto& r : room.windows) addOpening(r, true);
}

float FurniturePlanner::alongT(int w, float x, float y) const {
  const Rect& in = room_.interior;
  switch (w) {
    case 0: return x - in.x0;
    case 1: return y - in.y0;
    case 2: return in.x1 - x;
    default: return in.y1 - y;
  }
}

Frame FurniturePlanner::wallFrame(int w, float t, float hy, float gap) const {
  const Rect& in = room_.interior;
  const float d = gap + hy;
  switch (w) {
    case 0: return Frame::quarter(in.x0 + t, in.y0 + d, room_.floorZ, 0);
    case 1: return Frame::quarter(in.x1 - d, in.y0 + t, room_.floorZ, 1);
    case 2: return Frame::quarter(in.x1 - t, in.y1 - d, room_.floorZ, 2);
    default: return Frame::quarter(in.x0 + d, in.y1 - t, room_.floorZ, 3);
  }
}

bool FurniturePlanner::fits(const Rect& foot, float z0, float z1, Mount mount) const {
  if (!inside(foot, room_.interior)) return false;
  for (const auto& k : room_.keepClear) {
    if (overlap(foot, k)) return false;
  }
  for (const auto& o : occupied_) {
    if (overlap(foot, o.foot, -0.005f) && z0 < o.z1 - 0.005f && o.z0 < z1 - 0.005f) return false;
  }
  if (mount != Mount::Ceiling) {
    for (const auto& op : openings_) {
      const bool avoid = op.door || mount == Mount::Tall || mount == Mount::Wall;
      if (avoid && overlap(foot, op.strip, 0.04f)) return false;
    }
  }
  if ((mount == Mount::Low || mount == Mount::Tall) && z0 < 0.5f && !walk_.allows(foot)) return false;
  return true;
}

void FurniturePlanner::occupy(const Rect& foot, float z0, float z1, Mount mount) {
  occupied_.push_back({foot, z0, z1});
  if ((mount == Mount::Low || mount == Mount::Tall) && z0 < 0.5f) walk_.block(foot);
}

std::optional<Slot> FurniturePlanner::findWall(const WallSpec& spec, std::mt19937_64& rng) const {
  std::vector<int> walls = {0, 1, 2, 3};
  shuffleVector(rng, walls);
  if (spec.longestFirst) {
    std::stable_sort(walls.begin(), walls.end(), [&](int a, int b) { return wallLength(a) > wallLength(b); });
  }
  const float step = 0.05f;
  for (int w : walls) {
    if (spec.wall >= 0 && w != spec.wall) continue;
    const float len = wallLength(w), tmin = spec.hx + 0.01f, tmax = len - spec.hx - 0.01f;
    if (tmax < tmin) continue;
    std::vector<float> ts;
    const int n = int((tmax - tmin) / step) + 1;
    for (int k = 0; k < n; ++k) ts.push_back(tmin + step * float(k));
    if (ts.back() < tmax - 1e-3f) ts.push_back(tmax);
    switch (spec.pref) {
      case WallSpec::Any: shuffleVector(rng, ts); break;
      case WallSpec::Corner:
        std::stable_sort(ts.begin(), ts.end(),
                         [&](float a, float b) { return std::min(a - tmin, tmax - a) < std::min(b - tmin, tmax - b); });
        break;
      case WallSpec::Center:
        std::stable_sort(ts.begin(), ts.end(),
                         [&](float a, float b) { return std::abs(a - len * 0.5f) < std::abs(b - len * 0.5f); });
        break;
      case WallSpec::Near:
        std::stable_sort(ts.begin(), ts.end(),
                         [&](float a, float b) { return std::abs(a - spec.nearT) < std::abs(b - spec.nearT); });
        break;
    }
    for (float t : ts) {
      const Frame f = wallFrame(w, t, spec.hy, spec.gap);
      const Rect foot = f.foot(0, 0, spec.hx, spec.hy);
      if (fits(foot, spec.z0, spec.z1, spec.mount)) return Slot{f, foot, w, t};
    }
  }
  return std::nullopt;
}

std::optional<Slot> FurniturePlanner::findFree(float x, float y, float hx, float hy, int q, float z1, float reach) const {
  for (float r = 0; r <= reach + 1e-4f; r += 0.1f) {
    const int n = r == 0 ? 1 : int(2.0f * kPi * r / 0.1f);
    for (int k = 0; k < n; ++k) {
      const float a = 2.0f * kPi * float(k) / float(n);
      const Frame f = Frame::quarter(x + r * std::cos(a), y + r * std::sin(a), room_.floorZ, q);
      const Rect foot = f.foot(0, 0, hx, hy);
      if (fits(foot, 0, z1, Mount::Low)) return Slot{f, foot, -1, 0};
    }
  }
  return std::nullopt;
}

void FurniturePlanner::addOpening(const Rect& r, bool isWindow) {
  const Rect& in = room_.interior;
  const float mx = (r.x0 + r.x1) * 0.5f, my = (r.y0 + r.y1) * 0.5f;
  const float dist[4] = {std::abs(my - in.y0), std::abs(mx - in.x1), std::abs(my - in.y1), std::abs(mx - in.x0)};
  const bool alongX = (r.x1 - r.x0) >= (r.y1 - r.y0);
  int best = -1;
  for (int w = 0; w < 4; ++w) {
    if ((w % 2 == 0) != alongX) continue;
    if (best < 0 || dist[w] < dist[best]) best = w;
  }
  if (best < 0 || dist[best] > 0.5f) return;
  RoomOpening op;
  op.wall = best;
  const float d = 0.12f;
  if (best % 2 == 0) {
    const float a = std::max(r.x0, in.x0), b = std::min(r.x1, in.x1);
    op.strip = best == 0 ? Rect{a, in.y0, b, in.y0 + d} : Rect{a, in.y1 - d, b, in.y1};
    op.a = alongT(best, best == 0 ? a : b, 0);
    op.b = alongT(best, best == 0 ? b : a, 0);
  } else {
    const float a = std::max(r.y0, in.y0), b = std::min(r.y1, in.y1);
    op.strip = best == 1 ? Rect{in.x1 - d, a, in.x1, b} : Rect{in.x0, a, in.x0 + d, b};
    op.a = alongT(best, 0, best == 1 ? a : b);
    op.b = alongT(best, 0, best == 1 ? b : a);
  }
  if (op.b <= op.a) return;
  if (isWindow) {
    op.door = false;
  } else if (!room_.windows.empty()) {
    op.door = true;
    for (const auto& wr : room_.windows) op.door = op.door && !overlap(r, wr, 0.05f);
  } else {
    op.door = false;
    for (const auto& k : room_.keepClear) op.door = op.door || overlap(inflate(op.strip, 0.15f), k);
  }
  openings_.push_back(op);
}

}  // namespace justask::scene::furniture
