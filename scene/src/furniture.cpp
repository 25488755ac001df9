// Furniture of the procedural houses. Each item is built in a local frame whose origin is the
// centre of its footprint on the floor, local +y its front (away from the wall it stands
// against), metres. A FurniturePlanner keeps the room's occupied boxes, the wall openings and a
// 10 cm walkability grid, and finds wall slots / free spots that stay out of keepClear, off other
// furniture (in 3D, so pictures hang above sofas), away from doorways (and windows for tall
// or wall-mounted things), and that keep every keepClear area reachable for the robot.

#include "furniture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "justask/scene/mpcat40.h"
#include "random.h"

namespace justask::scene {

namespace {

constexpr float kPi = 3.14159265358979f;
/// Fewest sides of a round part (cylinders, tubes, cones, ellipsoids).
constexpr int kMinRound = 20;

bool overlap(const Rect& a, const Rect& b, float margin = 0) {
  return a.x0 < b.x1 + margin && b.x0 < a.x1 + margin && a.y0 < b.y1 + margin && b.y0 < a.y1 + margin;
}
Rect inflate(const Rect& r, float m) { return {r.x0 - m, r.y0 - m, r.x1 + m, r.y1 + m}; }
bool inside(const Rect& inner, const Rect& outer, float eps = 1e-4f) {
  return inner.x0 >= outer.x0 - eps && inner.y0 >= outer.y0 - eps && inner.x1 <= outer.x1 + eps &&
         inner.y1 <= outer.y1 + eps;
}
Vec3f v3(float x, float y, float z) { return {x, y, z}; }

/// A local frame on the floor: origin (x, y, z), rotated by `yaw` about z. Local +y is the
/// object's front (away from the wall it stands against), local +x runs along that wall.
struct Frame {
  float x = 0, y = 0, z = 0, yaw = 0, c = 1, s = 0;
  static Frame quarter(float x, float y, float z, int q) {
    static const float kC[4] = {1, 0, -1, 0}, kS[4] = {0, 1, 0, -1};
    const int k = ((q % 4) + 4) % 4;
    return {x, y, z, float(k) * kPi * 0.5f, kC[k], kS[k]};
  }
  Vec3f at(float lx, float ly, float lz) const { return {x + c * lx - s * ly, y + s * lx + c * ly, z + lz}; }
  Vec3f at(const Vec3f& p) const { return at(p.x, p.y, p.z); }
  /// Same orientation, origin moved by local (lx, ly).
  Frame shifted(float lx, float ly) const {
    Frame f = *this;
    const Vec3f p = at(lx, ly, 0);
    f.x = p.x;
    f.y = p.y;
    return f;
  }
  /// Axis-aligned world rect of the local rect centred at (lx, ly) with half extents (hx, hy).
  Rect foot(float lx, float ly, float hx, float hy) const {
    const Vec3f p = at(lx, ly, 0);
    const float ex = std::abs(c) * hx + std::abs(s) * hy, ey = std::abs(s) * hx + std::abs(c) * hy;
    return {p.x - ex, p.y - ey, p.x + ex, p.y + ey};
  }
};

Vec3f sub(const Vec3f& a, const Vec3f& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3f add(const Vec3f& a, const Vec3f& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3f mul(const Vec3f& a, float k) { return {a.x * k, a.y * k, a.z * k}; }
Vec3f cross(const Vec3f& a, const Vec3f& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Vec3f normalize(const Vec3f& v) {
  const float l = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  return l > 0 ? mul(v, 1.0f / l) : Vec3f{0, 0, 1};
}

/// Builds one object's triangles in its local frame and records its SceneObject (the box in
/// the frame's orientation that bounds its vertices). One builder open at a time.
class ObjectBuilder {
 public:
  ObjectBuilder(MeshBuilder& mb, std::vector<SceneObject>& objects, int room, const char* category, const Frame& f)
      : mb_(mb), objects_(objects), f_(f), name_(category) {
    const int cat = mpcat40Index(category);
    if (cat < 0) throw std::logic_error(std::string("furnishRoom: unknown mpcat40 category ") + category);
    ids_ = {cat, int(objects.size()), room};
    v0_ = mb.scene().positions.size();
  }
  ObjectBuilder(const ObjectBuilder&) = delete;
  ObjectBuilder& operator=(const ObjectBuilder&) = delete;
  ~ObjectBuilder() {
    if (!done_) finish();
  }

  /// Box with bottom centre at local (lx, ly, lz), half extents hx, hy, height h, turned by yaw.
  void box(float lx, float ly, float lz, float hx, float hy, float h, int mat, float uv = 1.0f, float yaw = 0) {
    const Vec3f c = f_.at(lx, ly, lz);
    mb_.addBox(c.x, c.y, c.z, hx, hy, h, f_.yaw + yaw, mat, ids_, uv);
  }
  /// Upright cylinder, bottom centre at local (lx, ly, lz).
  void cyl(float lx, float ly, float lz, float r, float h, int seg, int mat, float uv = 1.0f) {
    seg = std::max(seg, kMinRound);
    const Vec3f c = f_.at(lx, ly, lz);
    mb_.addCylinder(c.x, c.y, c.z, r, h, seg, mat, ids_, uv);
  }
  /// Closed cylinder of radius r between local points a and b.
  void tube(const Vec3f& a, const Vec3f& b, float r, int seg, int mat, float uv = 1.0f) {
    seg = std::max(seg, kMinRound);
    const Vec3f A = f_.at(a), B = f_.at(b);
    const Vec3f d = normalize(sub(B, A));
    const Vec3f ref = std::abs(d.z) < 0.9f ? Vec3f{0, 0, 1} : Vec3f{1, 0, 0};
    const Vec3f u = normalize(cross(d, ref)), w = cross(d, u);
    std::vector<Vec3f> ra, rb;
    for (int i = 0; i < seg; ++i) {
      const float t = 2.0f * kPi * float(i) / float(seg);
      const Vec3f o = add(mul(u, r * std::cos(t)), mul(w, r * std::sin(t)));
      ra.push_back(add(A, o));
      rb.push_back(add(B, o));
    }
    for (int i = 0; i < seg; ++i) {
      const size_t j = size_t(i), k = size_t((i + 1) % seg);
      mb_.addQuad(ra[j], ra[k], rb[k], rb[j], mat, ids_, uv);
      mb_.addTriangle(B, rb[j], rb[k], mat, ids_, uv);
      mb_.addTriangle(A, ra[k], ra[j], mat, ids_, uv);
    }
  }
  /// Closed truncated cone: radius r0 at local height lz, r1 at lz + h.
  void frustum(float lx, float ly, float lz, float r0, float r1, float h, int seg, int mat, float uv = 1.0f) {
    seg = std::max(seg, kMinRound);
    const Vec3f cb = f_.at(lx, ly, lz), ct = f_.at(lx, ly, lz + h);
    auto ring = [&](const Vec3f& c, float r, int i) {
      const float t = 2.0f * kPi * float(i) / float(seg);
      return Vec3f{c.x + r * std::cos(t), c.y + r * std::sin(t), c.z};
    };
    for (int i = 0; i < seg; ++i) {
      const Vec3f b0 = ring(cb, r0, i), b1 = ring(cb, r0, i + 1), t0 = ring(ct, r1, i), t1 = ring(ct, r1, i + 1);
      if (r1 < 1e-4f) {
        mb_.addTriangle(b0, b1, ct, mat, ids_, uv);
      } else {
        mb_.addQuad(b0, b1, t1, t0, mat, ids_, uv);
        mb_.addTriangle(ct, t0, t1, mat, ids_, uv);
      }
      if (r0 > 1e-4f) mb_.addTriangle(cb, b1, b0, mat, ids_, uv);
    }
  }
  /// Ellipsoid centred at local (lx, ly, lz) with radii (rx, ry, rz), latitudes phi0..phi1.
  void ellipsoid(float lx, float ly, float lz, float rx, float ry, float rz, int seg, int rings, int mat,
                 float uv = 1.0f, float phi0 = -kPi * 0.5f, float phi1 = kPi * 0.5f) {
    seg = std::max(seg, kMinRound + 4);
    rings = std::max(rings, int(std::ceil(float(kMinRound) * (phi1 - phi0) / (2.0f * kPi))));
    auto p = [&](int ring, int i) {
      const float phi = phi0 + (phi1 - phi0) * float(ring) / float(rings);
      const float t = 2.0f * kPi * float(i) / float(seg);
      const float cr = std::cos(phi);
      return f_.at(lx + rx * cr * std::cos(t), ly + ry * cr * std::sin(t), lz + rz * std::sin(phi));
    };
    const bool southPole = phi0 <= -kPi * 0.5f + 1e-4f, northPole = phi1 >= kPi * 0.5f - 1e-4f;
    for (int k = 0; k < rings; ++k) {
      for (int i = 0; i < seg; ++i) {
        if (k == 0 && southPole) {
          mb_.addTriangle(p(0, 0), p(1, i + 1), p(1, i), mat, ids_, uv);
        } else if (k == rings - 1 && northPole) {
          mb_.addTriangle(p(k, i), p(k, i + 1), p(rings, 0), mat, ids_, uv);
        } else {
          mb_.addQuad(p(k, i), p(k, i + 1), p(k + 1, i + 1), p(k + 1, i), mat, ids_, uv);
        }
      }
    }
  }
  /// A planar quad given in local coordinates. With uv01 the texture spans it once: (0, 0) at
  /// p0, (1, 0) at p1, (1, 1) at p2, (0, 1) at p3.
  void quad(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2, const Vec3f& p3, int mat, bool uv01 = false,
            float uv = 1.0f) {
    const size_t base = mb_.scene().uvs.size();
    mb_.addQuad(f_.at(p0), f_.at(p1), f_.at(p2), f_.at(p3), mat, ids_, uv);
    if (uv01) {
      auto& uvs = mb_.scene().uvs;
      uvs[base] = {0, 0};
      uvs[base + 1] = {1, 0};
      uvs[base + 2] = {1, 1};
      uvs[base + 3] = {0, 1};
    }
  }
  /// A two-sided triangle (leaves).
  void leaf(const Vec3f& a, const Vec3f& b, const Vec3f& c, int mat) {
    mb_.addTriangle(f_.at(a), f_.at(b), f_.at(c), mat, ids_);
    mb_.addTriangle(f_.at(a), f_.at(c), f_.at(b), mat, ids_);
  }

  /// Records the SceneObject (once); nothing when no triangles were added.
  void finish() {
    done_ = true;
    const auto& pos = mb_.scene().positions;
    if (pos.size() == v0_) return;
    if (objects_.size() != size_t(ids_.instance)) throw std::logic_error("furnishRoom: nested object builders");
    Vec3f lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
    for (size_t i = v0_; i < pos.size(); ++i) {
      const float dx = pos[i].x - f_.x, dy = pos[i].y - f_.y;
      const Vec3f l{f_.c * dx + f_.s * dy, -f_.s * dx + f_.c * dy, pos[i].z - f_.z};
      lo = {std::min(lo.x, l.x), std::min(lo.y, l.y), std::min(lo.z, l.z)};
      hi = {std::max(hi.x, l.x), std::max(hi.y, l.y), std::max(hi.z, l.z)};
    }
    SceneObject o;
    o.index = ids_.instance;
    o.room = ids_.room;
    o.category = ids_.category;
    o.categoryName = name_;
    o.center = f_.at((lo.x + hi.x) * 0.5f, (lo.y + hi.y) * 0.5f, (lo.z + hi.z) * 0.5f);
    o.axis0 = {f_.c, f_.s, 0};
    o.axis1 = {-f_.s, f_.c, 0};
    o.halfSize = {(hi.x - lo.x) * 0.5f, (hi.y - lo.y) * 0.5f, (hi.z - lo.z) * 0.5f};
    objects_.push_back(o);
  }

 private:
  MeshBuilder& mb_;
  std::vector<SceneObject>& objects_;
  Frame f_;
  std::string name_;
  SemanticIds ids_;
  size_t v0_ = 0;
  bool done_ = false;
};

/// How an object meets the room: what it must keep away from.
enum class Mount {
  Low,      ///< stands on the floor, at most about 1 m high: may stand below windows
  Tall,     ///< stands on the floor and rises above window sills
  Wall,     ///< hangs on a wall above the floor
  Ceiling,  ///< hangs from the ceiling
};

struct Occupied {
  Rect foot;
  float z0, z1;  ///< above the floor, metres
};

/// The free floor the robot can roll on: 10 cm cells, blocked within robotRadius of furniture
/// and of the walls (except in keepClear areas, which reach through the doorways).
class WalkGrid {
 public:
  WalkGrid(const RoomSpace& room) : room_(room), r_(room.robotRadius) {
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

  /// Whether blocking `foot` (and everything already placed) keeps the keepClear areas
  /// connected, makes no pockets of floor and leaves a fair share of it.
  bool allows(const Rect& foot) const {
    std::vector<uint8_t> b = blocked_;
    mark(b, foot);
    const Stats s = stats(b);
    return s.ok && s.stray <= strayStart_ + 6 && s.main * 10 >= mainStart_ * 3;
  }
  void block(const Rect& foot) { mark(blocked_, foot); }

 private:
  static constexpr float kCell = 0.1f;
  struct Stats {
    bool ok = true;
    int main = 0, stray = 0;
  };
  float cx(int i) const { return room_.interior.x0 + (float(i) + 0.5f) * kCell; }
  float cy(int j) const { return room_.interior.y0 + (float(j) + 0.5f) * kCell; }

  void mark(std::vector<uint8_t>& b, const Rect& f) const {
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

  Stats stats(const std::vector<uint8_t>& b) const {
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

  const RoomSpace& room_;
  float r_;
  int nx_ = 1, ny_ = 1;
  std::vector<uint8_t> blocked_;
  std::vector<std::vector<int>> seeds_;
  int strayStart_ = 0, mainStart_ = 0;
};

/// A place found for an object against a wall.
struct Slot {
  Frame frame;  ///< origin at the footprint centre, on the floor
  Rect foot;
  int wall = 0;
  float t = 0;  ///< along the wall, metres from its start
};

struct WallSpec {
  float hx = 0.5f, hy = 0.3f;  ///< local half extents: along the wall, away from it
  float z0 = 0, z1 = 1;        ///< height range above the floor
  float gap = 0.02f;           ///< from the wall
  Mount mount = Mount::Low;
  enum Pref { Any, Corner, Center, Near } pref = Any;
  float nearT = 0;       ///< for Near
  int wall = -1;         ///< this wall only (-1: any)
  bool longestFirst = false;
};

/// A doorway or window seen from inside the room being furnished: the wall it is in, its span
/// along that wall and the thin strip of floor in front of it.
struct RoomOpening {
  int wall = 0;
  float a = 0, b = 0;
  Rect strip;
  bool door = false;
};

/// Where the furniture of one room may go: its occupied boxes, openings and walkable floor.
class FurniturePlanner {
 public:
  FurniturePlanner(const RoomSpace& room) : room_(room), walk_(room) {
    for (const auto& r : room.wallOpenings) addOpening(r, false);
    for (const auto& r : room.windows) addOpening(r, true);
  }

  float height() const { return room_.ceilingZ - room_.floorZ; }
  float wallLength(int w) const {
    const Rect& in = room_.interior;
    return (w % 2 == 0) ? in.x1 - in.x0 : in.y1 - in.y0;
  }
  /// Along-wall coordinate of the world point (x, y) for wall w.
  float alongT(int w, float x, float y) const {
    const Rect& in = room_.interior;
    switch (w) {
      case 0: return x - in.x0;
      case 1: return y - in.y0;
      case 2: return in.x1 - x;
      default: return in.y1 - y;
    }
  }
  Frame wallFrame(int w, float t, float hy, float gap) const {
    const Rect& in = room_.interior;
    const float d = gap + hy;
    switch (w) {
      case 0: return Frame::quarter(in.x0 + t, in.y0 + d, room_.floorZ, 0);
      case 1: return Frame::quarter(in.x1 - d, in.y0 + t, room_.floorZ, 1);
      case 2: return Frame::quarter(in.x1 - t, in.y1 - d, room_.floorZ, 2);
      default: return Frame::quarter(in.x0 + d, in.y1 - t, room_.floorZ, 3);
    }
  }

  /// Whether an object with footprint `foot` and heights z0..z1 (above the floor) may go there.
  bool fits(const Rect& foot, float z0, float z1, Mount mount) const {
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
  void occupy(const Rect& foot, float z0, float z1, Mount mount) {
    occupied_.push_back({foot, z0, z1});
    if ((mount == Mount::Low || mount == Mount::Tall) && z0 < 0.5f) walk_.block(foot);
  }

  std::optional<Slot> findWall(const WallSpec& spec, std::mt19937_64& rng) const {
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

  /// A free spot for a free-standing object of local half extents (hx, hy) facing `q`
  /// quarter turns, searched outwards from (x, y).
  std::optional<Slot> findFree(float x, float y, float hx, float hy, int q, float z1, float reach) const {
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

  const std::vector<RoomOpening>& openings() const { return openings_; }
  const RoomSpace& room() const { return room_; }

 private:
  void addOpening(const Rect& r, bool isWindow) {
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

  const RoomSpace& room_;
  WalkGrid walk_;
  std::vector<Occupied> occupied_;
  std::vector<RoomOpening> openings_;
};

// ---------------------------------------------------------------------------------------------
// The furnisher: item geometry and room recipes.

class Furnisher {
 public:
  Furnisher(const RoomSpace& room, const HouseStyle& st, std::mt19937_64& rng, MeshBuilder& mb,
            std::vector<SceneObject>& objects)
      : room_(room), st_(st), rng_(rng), mb_(mb), objects_(objects), planner_(room) {
    wood_ = chance24(rng_, 0.5f) ? st.lightWood : st.darkWood;
    otherWood_ = wood_ == st.lightWood ? st.darkWood : st.lightWood;
    fabric_ = st.fabrics.empty() ? st.bedding : pickOne(rng_, st.fabrics);
    accent_ = st.accents.empty() ? st.metal : pickOne(rng_, st.accents);
  }

  void run() {
    switch (room_.code) {
      case 'b': bedroom(); break;
      case 'a': bathroom(); break;
      case 't': toiletRoom(); break;
      case 'k': kitchen(); break;
      case 'l': livingRoom(false); break;
      case 'f': livingRoom(true); break;
      case 'v': livingRoom(true); break;
      case 'd': diningRoom(); break;
      case 'h': hallway(); break;
      case 'o': office(); break;
      case 'c': closet(); break;
      case 'j': laundry(); break;
      case 'e': entryway(); break;
      default: generic(); break;
    }
  }

 private:
  ObjectBuilder obj(const char* category, const Frame& f) {
    return ObjectBuilder(mb_, objects_, room_.room, category, f);
  }
  int accent() { return st_.accents.empty() ? st_.metal : pickOne(rng_, st_.accents); }
  int fabric() { return st_.fabrics.empty() ? st_.bedding : pickOne(rng_, st_.fabrics); }
  float H() const { return planner_.height(); }
  float area() const {
    const Rect& in = room_.interior;
    return (in.x1 - in.x0) * (in.y1 - in.y0);
  }
  float minSide() const {
    const Rect& in = room_.interior;
    return std::min(in.x1 - in.x0, in.y1 - in.y0);
  }
  float maxSide() const {
    const Rect& in = room_.interior;
    return std::max(in.x1 - in.x0, in.y1 - in.y0);
  }

  /// Finds a wall slot for (hx, hy, z0..z1) and occupies it.
  std::optional<Slot> place(WallSpec spec) {
    auto s = planner_.findWall(spec, rng_);
    if (s) planner_.occupy(s->foot, spec.z0, spec.z1, spec.mount);
    return s;
  }
  std::optional<Slot> placeSimple(float hx, float hy, float z1, Mount mount, WallSpec::Pref pref = WallSpec::Any,
                                  float z0 = 0, float gap = 0.02f) {
    WallSpec s;
    s.hx = hx;
    s.hy = hy;
    s.z0 = z0;
    s.z1 = z1;
    s.mount = mount;
    s.pref = pref;
    s.gap = gap;
    return place(s);
  }

  // ---- item geometry; every frame has its origin at the footprint centre on the floor, the
  // back (wall side) at local -hy and the front at +hy ----

  void tableLamp(const Frame& f, float z) {
    auto o = obj("lighting", f);
    o.cyl(0, 0, z, 0.07f, 0.025f, 16, st_.metal);
    o.tube(v3(0, 0, z + 0.02f), v3(0, 0, z + 0.3f), 0.012f, 8, st_.metal);
    o.frustum(0, 0, z + 0.2f, 0.15f, 0.1f, 0.2f, 24, st_.bedding, 0.5f);
  }

  void pillow(const Frame& f, float lx, float ly, float lz, float rx, float ry, float rz, int mat) {
    auto o = obj("cushion", f);
    o.ellipsoid(lx, ly, lz, rx, ry, rz, 16, 8, mat, 0.5f);
  }

  void bed(const Slot& s, float w, float l, bool nightstands) {
    const Frame& f = s.frame;
    const float hy = l * 0.5f + 0.04f, head = -hy;
    const float hb = uniform24(rng_, 0.9f, 1.2f);
    const bool upholstered = chance24(rng_, 0.4f);
    const int quilt = fabric();
    {
      auto o = obj("bed", f);
      o.box(0, head + 0.04f, 0, w * 0.5f + 0.03f, 0.04f, hb, upholstered ? fabric_ : wood_, upholstered ? 0.5f : 1.0f);
      o.box(0, 0.04f, 0.12f, w * 0.5f, l * 0.5f, 0.2f, wood_);
      for (float sx : {-1.0f, 1.0f}) {
        for (float sy : {-1.0f, 1.0f}) o.cyl(sx * (w * 0.5f - 0.05f), 0.04f + sy * (l * 0.5f - 0.05f), 0, 0.03f, 0.12f, 12, wood_);
      }
      o.box(0, 0.04f, 0.32f, w * 0.5f - 0.02f, l * 0.5f - 0.02f, 0.22f, st_.bedding, 0.5f);
      const float qy = 0.04f + l * 0.15f, qh = l * 0.35f;
      o.box(0, qy, 0.5f, w * 0.5f + 0.01f, qh, 0.06f, quilt, 0.5f);
      for (float sx : {-1.0f, 1.0f}) o.box(sx * (w * 0.5f + 0.01f), qy, 0.3f, 0.01f, qh, 0.26f, quilt, 0.5f);
      o.box(0, hy - 0.01f, 0.3f, w * 0.5f + 0.02f, 0.01f, 0.26f, quilt, 0.5f);
    }
    const int pillows = w > 1.2f ? 2 : 1;
    for (int k = 0; k < pillows; ++k) {
      const float px = pillows == 1 ? 0 : (k == 0 ? -w * 0.25f : w * 0.25f);
      const float rx = pillows == 1 ? w * 0.5f - 0.15f : w * 0.25f - 0.06f;
      pillow(f, px, head + 0.33f, 0.6f, rx, 0.17f, 0.07f, st_.bedding);
    }
    if (chance24(rng_, 0.5f)) pillow(f, 0, head + 0.5f, 0.64f, 0.2f, 0.08f, 0.17f, fabric());
    if (chance24(rng_, 0.3f)) {  // folded clothes at the foot
      auto o = obj("clothes", f);
      const int n = uniformInt(rng_, 1, 3);
      for (int k = 0; k < n; ++k) o.box(uniform24(rng_, -0.2f, 0.2f), hy - 0.35f, 0.56f + 0.04f * float(k), 0.18f, 0.14f, 0.04f, accent(), 0.5f);
    }
    if (nightstands) {
      const int count = w > 1.2f ? 2 : 1;
      const int side = chance24(rng_, 0.5f) ? 1 : -1;
      for (int k = 0; k < count; ++k) {
        const float sx = count == 2 ? (k == 0 ? -1.0f : 1.0f) : float(side);
        const Frame nf = f.shifted(sx * (w * 0.5f + 0.05f + 0.23f), head + 0.2f);
        chest(nf, 0.22f, 0.2f, 0.55f, 2, 1, wood_);
        if (chance24(rng_, 0.8f)) tableLamp(nf, 0.55f);
        if (chance24(rng_, 0.5f)) bookStack(nf, 0.0f, 0.08f, 0.55f);
      }
    }
  }

  /// Drawers (chest_of_drawers) of half width hx, half depth hy, height h.
  void chest(const Frame& f, float hx, float hy, float h, int rows, int cols, int mat, const char* category = "chest_of_drawers") {
    auto o = obj(category, f);
    o.box(0, -0.02f, 0.06f, hx, hy - 0.02f, h - 0.06f, mat);  // body: back at -hy, front at hy - 0.04
    for (float sx : {-1.0f, 1.0f}) {
      for (float sy : {-1.0f, 1.0f}) o.box(sx * (hx - 0.03f), -0.02f + sy * (hy - 0.06f), 0, 0.02f, 0.02f, 0.06f, mat);
    }
    const float dh = (h - 0.1f) / float(rows), dw = 2.0f * hx / float(cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const float x = -hx + dw * (float(c) + 0.5f), z = 0.08f + dh * float(r);
        o.box(x, hy - 0.03f, z, dw * 0.5f - 0.01f, 0.01f, dh - 0.02f, mat);
        o.tube(v3(x, hy - 0.02f, z + dh * 0.5f), v3(x, hy, z + dh * 0.5f), 0.012f, 10, st_.metal);
      }
    }
  }

  /// A cabinet with doors (wardrobe, sideboard, kitchen cabinet) of half extents hx, hy, height h.
  void cabinet(const Frame& f, float hx, float hy, float h, int doors, int mat, float z0 = 0, bool plinth = true) {
    auto o = obj("cabinet", f);
    const float pz = plinth ? 0.08f : 0.0f;
    // Body from the back (-hy) to hy - 0.055, doors to hy - 0.035, handles to hy.
    if (plinth) o.box(0, -0.05f, z0, hx - 0.02f, hy - 0.07f, pz, mat);
    o.box(0, -0.0275f, z0 + pz, hx, hy - 0.0275f, h - pz, mat);
    const float dw = 2.0f * hx / float(doors);
    for (int d = 0; d < doors; ++d) {
      const float x = -hx + dw * (float(d) + 0.5f);
      o.box(x, hy - 0.045f, z0 + pz + 0.02f, dw * 0.5f - 0.008f, 0.01f, h - pz - 0.04f, mat);
      const float hxSide = (d % 2 == 0) ? dw * 0.5f - 0.05f : -(dw * 0.5f - 0.05f);
      const float hz = z0 + (z0 > 0.5f ? pz + 0.12f : h - 0.18f);
      o.tube(v3(x + hxSide, hy - 0.01f, hz), v3(x + hxSide, hy - 0.01f, hz + 0.12f), 0.01f, 8, st_.metal);
      o.tube(v3(x + hxSide, hy - 0.035f, hz + 0.01f), v3(x + hxSide, hy - 0.01f, hz + 0.01f), 0.008f, 6, st_.metal);
      o.tube(v3(x + hxSide, hy - 0.035f, hz + 0.11f), v3(x + hxSide, hy - 0.01f, hz + 0.11f), 0.008f, 6, st_.metal);
    }
  }

  void chair(const Frame& f, int mat, bool cushion, float seatH = 0.46f) {
    auto o = obj("chair", f);
    const float hx = 0.22f, hy = 0.23f;
    for (float sx : {-1.0f, 1.0f}) {
      for (float sy : {-1.0f, 1.0f}) {  // turned legs
        const float lx = sx * (hx - 0.03f), ly = sy * (hy - 0.03f), lh = seatH - 0.04f;
        o.frustum(lx, ly, 0, 0.014f, 0.02f, lh * 0.6f, 16, mat);
        o.cyl(lx, ly, lh * 0.6f, 0.024f, lh * 0.1f, 16, mat);
        o.frustum(lx, ly, lh * 0.7f, 0.018f, 0.02f, lh * 0.3f, 16, mat);
      }
      o.tube(v3(sx * (hx - 0.03f), -hy + 0.03f, seatH), v3(sx * (hx - 0.03f), -hy + 0.01f, seatH + 0.45f), 0.018f, 10, mat);
    }
    o.box(0, 0, seatH - 0.04f, hx, hy, 0.04f, mat);
    if (cushion) o.box(0, 0.01f, seatH, hx - 0.02f, hy - 0.03f, 0.04f, fabric_, 0.5f);
    o.box(0, -hy + 0.02f, seatH + 0.22f, hx - 0.02f, 0.015f, 0.22f, mat);
  }

  void armchair(const Frame& f, float hx, float hy, int mat) {
    auto o = obj("chair", f);
    for (float sx : {-1.0f, 1.0f}) {
      for (float sy : {-1.0f, 1.0f}) o.cyl(sx * (hx - 0.06f), sy * (hy - 0.06f), 0, 0.025f, 0.1f, 10, wood_);
      o.box(sx * (hx - 0.08f), 0, 0.1f, 0.08f, hy, 0.45f, mat, 0.5f);
      o.tube(v3(sx * (hx - 0.08f), -hy, 0.58f), v3(sx * (hx - 0.08f), hy, 0.58f), 0.08f, 16, mat, 0.5f);
    }
    o.box(0, 0, 0.1f, hx - 0.16f, hy, 0.3f, mat, 0.5f);
    o.box(0, 0.05f, 0.4f, hx - 0.17f, hy - 0.16f, 0.08f, mat, 0.5f);
    o.box(0, -hy + 0.1f, 0.4f, hx - 0.16f, 0.1f, 0.45f, mat, 0.5f);
  }

  void sofa(const Frame& f, float w, float d, int mat) {
    const float hx = w * 0.5f, hy = d * 0.5f;
    const int seats = w > 2.0f ? 3 : 2;
    {
      auto o = obj("sofa", f);
      for (float sx : {-1.0f, 1.0f}) {
        for (float sy : {-1.0f, 1.0f}) o.cyl(sx * (hx - 0.07f), sy * (hy - 0.07f), 0, 0.025f, 0.1f, 12, wood_);
        o.box(sx * (hx - 0.1f), 0, 0.1f, 0.1f, hy, 0.5f, mat, 0.5f);
        o.tube(v3(sx * (hx - 0.1f), -hy + 0.02f, 0.6f), v3(sx * (hx - 0.1f), hy, 0.6f), 0.1f, 16, mat, 0.5f);
      }
      o.box(0, 0, 0.1f, hx - 0.2f, hy, 0.3f, mat, 0.5f);
      o.box(0, -hy + 0.1f, 0.4f, hx - 0.2f, 0.1f, 0.45f, mat, 0.5f);
      const float cw = (w - 0.4f) / float(seats);
      for (int k = 0; k < seats; ++k) {
        const float x = -hx + 0.2f + cw * (float(k) + 0.5f);
        o.box(x, 0.07f, 0.4f, cw * 0.5f - 0.01f, hy - 0.22f, 0.11f, mat, 0.5f);
        o.tube(v3(x - cw * 0.5f + 0.01f, hy - 0.15f, 0.455f), v3(x + cw * 0.5f - 0.01f, hy - 0.15f, 0.455f), 0.055f, 12, mat, 0.5f);
        o.box(x, -hy + 0.28f, 0.51f, cw * 0.5f - 0.02f, 0.07f, 0.3f, mat, 0.5f, 0);
      }
    }
    const int n = uniformInt(rng_, 1, 3);
    for (int k = 0; k < n; ++k) {
      const float x = (k == 0 ? -1.0f : (k == 1 ? 1.0f : 0.0f)) * (hx - 0.42f);
      pillow(f, x, -hy + 0.4f, 0.7f, 0.19f, 0.07f, 0.18f, k == 2 ? fabric() : accent());
    }
  }

  void table(const Frame& f, float hx, float hy, float h, int mat, bool round, bool shelf = false) {
    auto o = obj("table", f);
    if (round) {
      o.cyl(0, 0, h - 0.04f, std::min(hx, hy), 0.04f, 40, mat);
      o.cyl(0, 0, 0.0f, 0.25f, 0.03f, 24, mat);
      o.cyl(0, 0, 0.03f, 0.05f, h - 0.07f, 16, mat);
      return;
    }
    o.box(0, 0, h - 0.04f, hx, hy, 0.04f, mat);
    for (float sx : {-1.0f, 1.0f}) {
      for (float sy : {-1.0f, 1.0f}) o.box(sx * (hx - 0.05f), sy * (hy - 0.05f), 0, 0.025f, 0.025f, h - 0.04f, mat);
    }
    if (shelf) o.box(0, 0, 0.12f, hx - 0.05f, hy - 0.05f, 0.025f, mat);
  }

  void vase(const Frame& f, float lx, float ly, float z) {
    auto o = obj("objects", f);
    const float r = uniform24(rng_, 0.05f, 0.09f), h = uniform24(rng_, 0.15f, 0.35f);
    const int m = accent();
    o.frustum(lx, ly, z, r * 0.7f, r, h * 0.6f, 20, m);
    o.frustum(lx, ly, z + h * 0.6f, r, r * 0.45f, h * 0.4f, 20, m);
  }

  /// Plates, glasses and cutlery for each seat at a table top at height z (one object).
  /// Plates, glasses and cutlery at table-local places (x, y) facing (dx, dy) (unit, towards
  /// the table centre) on a top at height z (one object).
  void tableSettings(const Frame& f, const std::vector<std::array<float, 4>>& places, float z) {
    auto o = obj("objects", f);
    for (const auto& [x, y, dx, dy] : places) {
      o.cyl(x, y, z, 0.12f, 0.012f, 32, st_.ceramic);
      o.cyl(x, y, z + 0.012f, 0.085f, 0.004f, 32, st_.ceramic);
      // Sideways (to the diner's right) is (dy, -dx)... either side is fine for a glass.
      o.frustum(x + 0.15f * dx + 0.11f * dy, y + 0.15f * dy - 0.11f * dx, z, 0.028f, 0.035f, 0.12f, 20, st_.windowGlass);
      const float yaw = std::atan2(dy, dx) - kPi * 0.5f;
      for (float side : {-1.0f, 1.0f}) {
        o.box(x + side * 0.15f * dy, y - side * 0.15f * dx, z, 0.008f, 0.085f, 0.004f, st_.metal, 1.0f, yaw);
      }
    }
  }

  void fruitBowl(const Frame& f, float lx, float ly, float z) {
    auto o = obj("objects", f);
    const float r = uniform24(rng_, 0.12f, 0.16f);
    o.ellipsoid(lx, ly, z + 0.08f, r, r, 0.08f, 28, 6, chance24(rng_, 0.5f) ? st_.ceramic : st_.lightWood, 1.0f,
                -kPi * 0.5f, 0.0f);
    const int n = uniformInt(rng_, 3, 6);
    for (int k = 0; k < n; ++k) {
      const float a = 2.0f * kPi * float(k) / float(n), fr = uniform24(rng_, 0.035f, 0.045f);
      o.ellipsoid(lx + (r - fr - 0.02f) * 0.6f * std::cos(a), ly + (r - fr - 0.02f) * 0.6f * std::sin(a),
                  z + 0.06f + fr * 0.5f + 0.015f * float(k % 2), fr, fr, fr, 16, 8, accent());
    }
  }

  void bottles(const Frame& f, float lx, float ly, float z, int n) {
    auto o = obj("objects", f);
    for (int k = 0; k < n; ++k) {
      const float x = lx + 0.07f * float(k), r = uniform24(rng_, 0.02f, 0.035f), h = uniform24(rng_, 0.1f, 0.2f);
      const int m = accent();
      o.cyl(x, ly, z, r, h, 16, m);
      o.frustum(x, ly, z + h, r, r * 0.4f, 0.03f, 16, m);
      o.cyl(x, ly, z + h + 0.03f, r * 0.45f, 0.02f, 12, st_.ceramic);
    }
  }

  /// A wall clock high on a wall.
  void wallClock() {
    const float r = uniform24(rng_, 0.13f, 0.2f), zc = std::min(H() - r - 0.1f, uniform24(rng_, 1.8f, 2.0f));
    if (zc - r < 1.4f) return;
    WallSpec s;
    s.hx = r;
    s.hy = 0.025f;
    s.z0 = zc - r;
    s.z1 = zc + r;
    s.gap = 0.002f;
    s.mount = Mount::Wall;
    auto slot = place(s);
    if (!slot) return;
    auto o = obj("objects", slot->frame);
    o.tube(v3(0, -0.025f, zc), v3(0, 0.015f, zc), r, 48, chance24(rng_, 0.5f) ? st_.metal : wood_);
    o.tube(v3(0, 0.015f, zc), v3(0, 0.018f, zc), r * 0.9f, 48, st_.ceramic);
    for (int k = 0; k < 12; ++k) {
      const float a = 2.0f * kPi * float(k) / 12.0f;
      o.box(r * 0.78f * std::cos(a), 0.019f, zc + r * 0.78f * std::sin(a) - 0.006f, 0.004f, 0.002f, 0.012f, st_.screen);
    }
    o.box(0, 0.022f, zc, 0.004f, 0.002f, r * 0.55f, st_.screen, 1.0f, 0);
    o.box(r * 0.2f, 0.024f, zc - 0.004f, r * 0.2f, 0.002f, 0.008f, st_.screen);
  }

  void pots(const Frame& f, float z) {
    auto o = obj("objects", f);
    for (int k = 0; k < uniformInt(rng_, 1, 2); ++k) {
      const float x = k == 0 ? -0.13f : 0.13f, y = k == 0 ? -0.12f : 0.12f, r = uniform24(rng_, 0.08f, 0.1f), h = uniform24(rng_, 0.08f, 0.14f);
      o.cyl(x, y, z, r, h, 32, st_.metal);
      o.ellipsoid(x, y, z + h, r * 1.02f, r * 1.02f, 0.025f, 32, 4, st_.metal, 1.0f, 0.0f, kPi * 0.5f);
      o.tube(v3(x + r, y, z + h - 0.02f), v3(std::min(0.29f, x + r + 0.08f), y, z + h - 0.02f), 0.01f, 12, st_.screen);
    }
  }

  void bookStack(const Frame& f, float lx, float ly, float z) {
    auto o = obj("objects", f);
    const int n = uniformInt(rng_, 2, 4);
    float zz = z;
    for (int k = 0; k < n; ++k) {
      const float t = uniform24(rng_, 0.02f, 0.045f);
      o.box(lx + uniform24(rng_, -0.02f, 0.02f), ly, zz, uniform24(rng_, 0.1f, 0.14f), uniform24(rng_, 0.07f, 0.1f), t, accent(), 1.0f,
            uniform24(rng_, -0.3f, 0.3f));
      zz += t;
    }
  }

  void plant(const Frame& f, float lz, float height, float radius) {
    auto o = obj("plant", f);
    const float potR = std::min(radius * 0.6f, uniform24(rng_, 0.1f, 0.2f) * std::min(1.0f, height)), potH = potR * uniform24(rng_, 1.0f, 1.6f);
    o.frustum(0, 0, lz, potR * 0.75f, potR, potH, 24, st_.pot);
    o.cyl(0, 0, lz + potH, potR * 0.92f, 0.01f, 20, st_.soil);
    const float top = lz + height;
    if (chance24(rng_, 0.5f)) {  // bushy: foliage clusters on stems
      const int clusters = uniformInt(rng_, 4, 8);
      for (int k = 0; k < clusters; ++k) {
        const float a = 2.0f * kPi * float(k) / float(clusters) + uniform24(rng_, -0.3f, 0.3f);
        const float rr = uniform24(rng_, 0.0f, radius * 0.55f), cz = uniform24(rng_, lz + potH + (top - lz - potH) * 0.45f, top - radius * 0.3f);
        const float cr = std::min(radius * 0.45f, (top - lz) * 0.3f);
        const float x = rr * std::cos(a), y = rr * std::sin(a);
        o.tube(v3(0, 0, lz + potH), v3(x, y, cz), 0.008f, 6, st_.soil);
        o.ellipsoid(x, y, cz, cr, cr, cr * 0.85f, 14, 8, st_.plant);
      }
    } else {  // leafy: long leaves from the pot
      const int leaves = uniformInt(rng_, 24, 48);
      for (int k = 0; k < leaves; ++k) {
        const float a = 2.0f * kPi * float(k) * 0.618034f * 2.0f;
        const float len = uniform24(rng_, 0.5f, 1.0f) * (top - lz - potH), lean = uniform24(rng_, 0.2f, 0.9f);
        const float reach = std::min(radius, len * std::sin(lean));
        const float ca = std::cos(a), sa = std::sin(a);
        const Vec3f base = v3(0.02f * ca, 0.02f * sa, lz + potH);
        const Vec3f tip = v3(reach * ca, reach * sa, lz + potH + len * std::cos(lean));
        const Vec3f mid = v3(reach * 0.55f * ca, reach * 0.55f * sa, lz + potH + len * std::cos(lean) * 0.7f);
        const float wd = uniform24(rng_, 0.03f, 0.07f);
        const Vec3f side = v3(-sa * wd, ca * wd, 0);
        o.leaf(base, add(mid, side), tip, st_.plant);
        o.leaf(base, tip, sub(mid, side), st_.plant);
      }
    }
  }

  void floorPlant() {
    const float h = uniform24(rng_, 0.6f, 1.5f), r = uniform24(rng_, 0.22f, 0.38f);
    if (auto s = placeSimple(r, r, h, Mount::Low, WallSpec::Corner, 0, 0.05f)) plant(s->frame, 0, h, r);
  }

  /// A framed canvas (or mirror) hanging with its back at local -hy; bottom z0, size w x h.
  void framed(const Frame& f, float hy, float z0, float w, float h, int canvas, int frameMat, const char* category) {
    auto o = obj(category, f);
    const float ft = std::min(0.05f, std::min(w, h) * 0.08f), hx = w * 0.5f;
    o.box(0, 0, z0 + h - ft, hx, hy, ft, frameMat);
    o.box(0, 0, z0, hx, hy, ft, frameMat);
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - ft * 0.5f), 0, z0 + ft, ft * 0.5f, hy, h - 2 * ft, frameMat);
    o.box(0, -hy + 0.004f, z0 + ft, hx - ft, 0.004f, h - 2 * ft, frameMat);
    const float y = -hy + 0.0095f, a = hx - ft, zb = z0 + ft, zt = z0 + h - ft;
    o.quad(v3(a, y, zb), v3(-a, y, zb), v3(-a, y, zt), v3(a, y, zt), canvas, true);
  }

  void picture(float zCenter = -1) {
    if (st_.pictures.empty()) return;
    const float w = uniform24(rng_, 0.4f, 1.1f), h = std::min(w * uniform24(rng_, 0.6f, 1.3f), 0.9f);
    const float zc = zCenter > 0 ? zCenter : uniform24(rng_, 1.45f, 1.65f);
    const float z0 = std::max(0.9f, std::min(zc - h * 0.5f, H() - 0.25f - h));
    WallSpec s;
    s.hx = w * 0.5f;
    s.hy = 0.02f;
    s.gap = 0.002f;
    s.z0 = z0;
    s.z1 = z0 + h;
    s.mount = Mount::Wall;
    s.pref = WallSpec::Any;
    if (auto slot = place(s)) {
      const int frameMat = chance24(rng_, 0.5f) ? st_.darkWood : (chance24(rng_, 0.5f) ? st_.metal : st_.paintedWood);
      framed(slot->frame, 0.02f, z0, w, h, pickOne(rng_, st_.pictures), frameMat, "picture");
    }
  }

  /// A picture centred above the slot's object at height z0.
  void pictureAbove(const Slot& below, float z0, float maxW) {
    if (st_.pictures.empty() || H() - z0 < 0.5f) return;
    const float w = std::min(maxW, uniform24(rng_, 0.5f, 1.2f)), h = std::min(uniform24(rng_, 0.35f, 0.8f), H() - z0 - 0.2f);
    WallSpec s;
    s.hx = w * 0.5f;
    s.hy = 0.02f;
    s.gap = 0.002f;
    s.z0 = z0;
    s.z1 = z0 + h;
    s.mount = Mount::Wall;
    s.pref = WallSpec::Near;
    s.nearT = below.t;
    s.wall = below.wall;
    if (auto slot = place(s); slot && std::abs(slot->t - below.t) < 0.3f) {
      framed(slot->frame, 0.02f, z0, w, h, pickOne(rng_, st_.pictures), chance24(rng_, 0.5f) ? st_.darkWood : st_.metal,
             "picture");
    }
  }

  void mirrorAbove(const Slot& below, float z0, float w, float h) {
    WallSpec s;
    s.hx = w * 0.5f;
    s.hy = 0.02f;
    s.gap = 0.002f;
    s.z0 = z0;
    s.z1 = std::min(z0 + h, H() - 0.05f);
    s.mount = Mount::Wall;
    s.pref = WallSpec::Near;
    s.nearT = below.t;
    s.wall = below.wall;
    if (auto slot = place(s); slot && std::abs(slot->t - below.t) < 0.25f) {
      framed(slot->frame, 0.02f, z0, w, s.z1 - z0, st_.mirror, chance24(rng_, 0.5f) ? st_.metal : wood_, "mirror");
    }
  }

  void mirrorOnWall(float z0, float w, float h) {
    WallSpec s;
    s.hx = w * 0.5f;
    s.hy = 0.02f;
    s.gap = 0.002f;
    s.z0 = z0;
    s.z1 = std::min(z0 + h, H() - 0.05f);
    s.mount = Mount::Wall;
    if (auto slot = place(s)) framed(slot->frame, 0.02f, z0, w, s.z1 - z0, st_.mirror, st_.metal, "mirror");
  }

  void ceilingLamps(int count) {
    const Rect& in = room_.interior;
    const bool alongX = (in.x1 - in.x0) >= (in.y1 - in.y0);
    const bool pendant = chance24(rng_, 0.5f);
    const float drop = pendant ? std::min(0.6f, std::max(0.15f, H() - 2.1f)) : 0.0f;
    for (int k = 0; k < count; ++k) {
      const float t = (float(k) + 0.5f) / float(count);
      float x = alongX ? in.x0 + (in.x1 - in.x0) * t : (in.x0 + in.x1) * 0.5f;
      float y = alongX ? (in.y0 + in.y1) * 0.5f : in.y0 + (in.y1 - in.y0) * t;
      ceilingLamp(x, y, pendant, drop);
    }
  }

  void ceilingLamp(float x, float y, bool pendant, float drop) {
    const float r = pendant ? 0.2f : 0.22f;
    const float z1 = H(), z0 = H() - (pendant ? drop + 0.25f : 0.15f);
    for (float dx : {0.0f, 0.3f, -0.3f, 0.6f, -0.6f}) {
      for (float dy : {0.0f, 0.3f, -0.3f}) {
        const Frame f = Frame::quarter(x + dx, y + dy, room_.floorZ, 0);
        const Rect foot = f.foot(0, 0, r, r);
        if (!planner_.fits(foot, z0, z1, Mount::Ceiling)) continue;
        planner_.occupy(foot, z0, z1, Mount::Ceiling);
        auto o = obj("lighting", f);
        o.cyl(0, 0, z1 - 0.02f, 0.06f, 0.02f, 16, st_.paintedWood);
        if (pendant) {
          o.tube(v3(0, 0, z1 - 0.02f), v3(0, 0, z1 - drop), 0.006f, 6, st_.metal);
          o.frustum(0, 0, z1 - drop - 0.22f, r, 0.05f, 0.22f, 28, chance24(rng_, 0.5f) ? st_.metal : accent_);
          o.ellipsoid(0, 0, z1 - drop - 0.22f, 0.05f, 0.05f, 0.06f, 12, 6, st_.lamp);
        } else {
          o.ellipsoid(0, 0, z1 - 0.02f, r, r, 0.12f, 24, 6, st_.lamp, 1.0f, -kPi * 0.5f, 0.0f);
        }
        return;
      }
    }
  }

  void floorLamp(const Frame& f) {
    auto o = obj("lighting", f);
    o.cyl(0, 0, 0, 0.15f, 0.03f, 24, st_.metal);
    o.tube(v3(0, 0, 0.03f), v3(0, 0, 1.45f), 0.014f, 10, st_.metal);
    o.frustum(0, 0, 1.3f, 0.22f, 0.15f, 0.3f, 28, st_.bedding, 0.5f);
  }

  void curtains() {
    for (const auto& op : planner_.openings()) {
      if (op.door) continue;
      const float len = planner_.wallLength(op.wall);
      const float z1 = H() - 0.05f;
      const int mat = fabric();
      const float pw = 0.28f;
      const float ta = std::max(pw * 0.5f + 0.01f, op.a - pw * 0.5f + 0.08f);
      const float tb = std::min(len - pw * 0.5f - 0.01f, op.b + pw * 0.5f - 0.08f);
      const Frame fa = planner_.wallFrame(op.wall, ta, 0.05f, 0.03f), fb = planner_.wallFrame(op.wall, tb, 0.05f, 0.03f);
      const Rect a = fa.foot(0, 0, pw * 0.5f, 0.05f), b = fb.foot(0, 0, pw * 0.5f, 0.05f);
      if (!planner_.fits(a, 0, z1, Mount::Ceiling) || !planner_.fits(b, 0, z1, Mount::Ceiling)) continue;
      if (!planner_.fits(a, 0, z1, Mount::Low) || !planner_.fits(b, 0, z1, Mount::Low)) continue;
      const Rect whole{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
      bool clear = true;
      for (const auto& k : room_.keepClear) clear = clear && !overlap(whole, k);
      if (!clear) continue;
      planner_.occupy(a, 0, z1, Mount::Low);
      planner_.occupy(b, 0, z1, Mount::Low);
      // Both panels and the rod in the frame of the first panel.
      auto o = obj("curtain", fa);
      const float span = tb - ta;
      for (float base : {0.0f, span}) {
        for (int k = 0; k < 5; ++k) {
          const float x = base - pw * 0.5f + 0.03f + 0.055f * float(k);
          o.tube(v3(x, (k % 2 == 0) ? 0.01f : -0.01f, 0.02f), v3(x, (k % 2 == 0) ? 0.01f : -0.01f, z1 - 0.06f), 0.03f, 10, mat, 0.5f);
        }
      }
      o.tube(v3(-pw * 0.5f, 0.0f, z1 - 0.04f), v3(span + pw * 0.5f, 0.0f, z1 - 0.04f), 0.012f, 8, st_.metal);
    }
  }

  void bookcase(const Frame& f, float hx, float hy, float h, int mat) {
    const int shelves = std::max(2, int((h - 0.1f) / 0.35f));
    const float gap = (h - 0.08f) / float(shelves);
    {
      auto o = obj("shelving", f);
      for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.01f), 0, 0, 0.01f, hy, h, mat);
      o.box(0, -hy + 0.005f, 0, hx - 0.02f, 0.005f, h, mat);
      for (int k = 0; k <= shelves; ++k) o.box(0, 0, std::min(h - 0.02f, 0.06f + gap * float(k)), hx - 0.02f, hy, 0.02f, mat);
      o.box(0, hy - 0.01f, 0, hx - 0.02f, 0.01f, 0.06f, mat);
    }
    auto o = obj("objects", f);
    for (int k = 0; k < shelves; ++k) {
      const float z = 0.08f + gap * float(k);
      float x = -hx + 0.03f;
      while (x < hx - 0.06f) {
        if (chance24(rng_, 0.12f)) {
          x += uniform24(rng_, 0.05f, 0.2f);
          continue;
        }
        const float t = uniform24(rng_, 0.018f, 0.05f), bh = std::min(gap - 0.04f, uniform24(rng_, 0.16f, 0.3f));
        if (x + t > hx - 0.03f) break;
        const float bd = std::min(hy - 0.02f, uniform24(rng_, 0.1f, 0.15f));
        o.box(x + t * 0.5f, -hy + 0.01f + bd, z, t * 0.5f, bd, bh, accent(), 0.3f);
        x += t + 0.002f;
      }
    }
  }

  void tv(const Frame& f, float w, float z0, bool stand) {
    auto o = obj("tv_monitor", f);
    const float h = w * 0.5625f;
    const float zp = stand ? z0 + 0.08f : z0;
    o.box(0, 0, zp, w * 0.5f, 0.025f, h, st_.screen);
    if (stand) {
      o.box(0, 0, z0, 0.18f, 0.1f, 0.015f, st_.screen);
      o.box(0, -0.01f, z0, 0.03f, 0.015f, 0.1f, st_.screen);
    } else {
      o.box(0, -0.045f, zp + h * 0.3f, 0.15f, 0.02f, h * 0.4f, st_.metal);
    }
  }

  void fireplace(const Slot& s, float w, float d, float h) {
    const Frame& f = s.frame;
    const float hy = d * 0.5f + 0.12f, back = -hy, hx = w * 0.5f;
    auto o = obj("fireplace", f);
    const float pillar = 0.28f, open = h * 0.62f;
    o.box(0, 0, 0, hx, hy, 0.06f, st_.counterTop);                                     // hearth
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - pillar * 0.5f - 0.05f), back + d * 0.5f, 0.06f, pillar * 0.5f, d * 0.5f, h - 0.12f, st_.brick);
    o.box(0, back + d * 0.5f, 0.06f + open, hx - 0.05f, d * 0.5f, h - 0.12f - open, st_.brick);
    o.box(0, back + 0.05f, 0.06f, hx - 0.05f - pillar, 0.05f, open, st_.screen);          // firebox back
    o.box(0, back + d * 0.5f, 0.06f, hx - 0.05f - pillar, d * 0.5f - 0.1f, 0.01f, st_.screen);
    o.box(0, back + d * 0.5f + 0.03f, h - 0.06f, hx, d * 0.5f + 0.03f, 0.06f, st_.darkWood);  // mantel
    for (int k = 0; k < 3; ++k) {
      const float z = 0.1f + 0.07f * float(k == 2);
      const float x0 = -0.25f + 0.06f * float(k), y = back + d * 0.5f - 0.05f + 0.06f * float(k == 1);
      o.tube(v3(x0, y, z), v3(x0 + 0.45f, y + 0.04f, z), 0.04f, 12, st_.darkWood);
    }
  }

  void toilet(const Frame& f) {
    auto o = obj("toilet", f);
    o.ellipsoid(0, 0.02f, 0.2f, 0.16f, 0.22f, 0.2f, 20, 10, st_.ceramic, 1.0f, -kPi * 0.5f, kPi * 0.25f);
    o.ellipsoid(0, 0.02f, 0.12f, 0.12f, 0.16f, 0.12f, 16, 6, st_.ceramic, 1.0f, -kPi * 0.5f, 0.0f);
    o.ellipsoid(0, 0.03f, 0.36f, 0.185f, 0.245f, 0.025f, 20, 6, st_.ceramic);
    o.ellipsoid(0, 0.03f, 0.39f, 0.18f, 0.24f, 0.02f, 20, 6, chance24(rng_, 0.5f) ? st_.ceramic : st_.paintedWood);
    o.box(0, -0.27f, 0.3f, 0.18f, 0.08f, 0.48f, st_.ceramic);
    o.box(0, -0.27f, 0.78f, 0.19f, 0.09f, 0.03f, st_.ceramic);
    o.cyl(0, -0.27f, 0.81f, 0.025f, 0.01f, 16, st_.metal);
  }

  void faucet(ObjectBuilder& o, float x, float y, float z, float reach) {
    o.cyl(x, y, z, 0.025f, 0.03f, 12, st_.metal);
    o.tube(v3(x, y, z), v3(x, y, z + 0.22f), 0.012f, 10, st_.metal);
    o.tube(v3(x, y, z + 0.22f), v3(x, y + reach, z + 0.22f), 0.012f, 10, st_.metal);
    o.tube(v3(x, y + reach, z + 0.22f), v3(x, y + reach, z + 0.17f), 0.012f, 10, st_.metal);
    o.tube(v3(x + 0.05f, y, z + 0.1f), v3(x + 0.1f, y, z + 0.1f), 0.008f, 8, st_.metal);
  }

  /// A vanity: cabinet with a top, and a basin (sink) on it.
  void vanity(const Slot& s, float hx, float hy) {
    const float h = 0.82f;
    cabinet(s.frame, hx, hy, h, hx > 0.45f ? 2 : 1, chance24(rng_, 0.5f) ? st_.paintedWood : wood_);
    auto o = obj("sink", s.frame);
    o.box(0, 0, h, hx, hy, 0.03f, st_.counterTop);
    o.ellipsoid(0, 0.02f, h + 0.13f, std::min(0.22f, hx - 0.05f), std::min(0.18f, hy - 0.1f), 0.1f, 24, 6, st_.ceramic, 1.0f,
                -kPi * 0.5f, 0.0f);
    o.ellipsoid(0, 0.02f, h + 0.125f, std::min(0.2f, hx - 0.07f), std::min(0.16f, hy - 0.12f), 0.005f, 24, 2, st_.metal);
    faucet(o, 0, -hy + 0.06f, h + 0.03f, 0.12f);
  }

  void pedestalSink(const Frame& f) {
    auto o = obj("sink", f);
    o.frustum(0, -0.05f, 0, 0.09f, 0.06f, 0.7f, 20, st_.ceramic);
    o.ellipsoid(0, 0.0f, 0.85f, 0.25f, 0.2f, 0.12f, 24, 6, st_.ceramic, 1.0f, -kPi * 0.5f, 0.0f);
    o.ellipsoid(0, 0.0f, 0.845f, 0.22f, 0.17f, 0.005f, 24, 2, st_.metal);
    faucet(o, 0, -0.16f, 0.85f, 0.1f);
  }

  void bathtub(const Frame& f, float hx, float hy) {
    auto o = obj("bathtub", f);
    const float h = 0.55f, t = 0.07f;
    o.box(0, 0, 0, hx, hy, 0.08f, st_.ceramic);
    for (float sy : {-1.0f, 1.0f}) o.box(0, sy * (hy - t * 0.5f), 0.08f, hx, t * 0.5f, h - 0.08f, st_.ceramic);
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - t * 0.5f), 0, 0.08f, t * 0.5f, hy - t, h - 0.08f, st_.ceramic);
    o.ellipsoid(0, 0, h - 0.03f, hx - t, hy - t, h - 0.15f, 32, 6, st_.ceramic, 1.0f, -kPi * 0.5f, 0.0f);  // basin
    o.cyl(-hx + 0.3f, 0, 0.08f, 0.03f, 0.01f, 12, st_.metal);
    o.tube(v3(-hx + t * 0.5f, 0, h), v3(-hx + t * 0.5f, 0, h + 0.15f), 0.015f, 10, st_.metal);
    o.tube(v3(-hx + t * 0.5f, 0, h + 0.15f), v3(-hx + 0.2f, 0, h + 0.15f), 0.015f, 10, st_.metal);
    for (float sy : {-1.0f, 1.0f}) o.tube(v3(-hx + t * 0.5f, sy * 0.08f, h), v3(-hx + t * 0.5f, sy * 0.08f, h + 0.06f), 0.02f, 10, st_.metal);
  }

  /// A shower in a corner: tray, glass on the open sides, a head on the back wall.
  void shower(const Slot& s, float hx, float hy, int cornerSide) {
    auto o = obj("shower", s.frame);
    const float h = std::min(2.0f, H() - 0.1f);
    o.box(0, 0, 0, hx, hy, 0.06f, st_.ceramic);
    o.cyl(0, 0, 0.06f, 0.04f, 0.004f, 16, st_.metal);
    const float in = 0.015f;  // glass and rails stand this far inside the tray's edge
    o.box(0, hy - in, 0.06f, hx - in, 0.006f, h - 0.06f - in, st_.windowGlass);
    o.tube(v3(-hx + in, hy - in, h - in), v3(hx - in, hy - in, h - in), 0.012f, 8, st_.metal);
    for (float sx : {-1.0f, 1.0f}) {
      if ((sx < 0 && cornerSide == -1) || (sx > 0 && cornerSide == 1)) continue;
      o.box(sx * (hx - in), 0, 0.06f, 0.006f, hy - in, h - 0.06f - in, st_.windowGlass);
      o.tube(v3(sx * (hx - in), -hy + in, h - in), v3(sx * (hx - in), hy - in, h - in), 0.012f, 8, st_.metal);
      o.tube(v3(sx * (hx - in), hy - in, 0.06f), v3(sx * (hx - in), hy - in, h - in), 0.012f, 8, st_.metal);
    }
    o.tube(v3(0, -hy + 0.03f, 1.0f), v3(0, -hy + 0.03f, 1.95f), 0.012f, 10, st_.metal);
    o.tube(v3(0, -hy + 0.03f, 1.95f), v3(0, -hy + 0.25f, 1.95f), 0.012f, 10, st_.metal);
    o.cyl(0, -hy + 0.25f, 1.9f, 0.1f, 0.04f, 24, st_.metal);
    o.box(0, -hy + 0.03f, 1.05f, 0.05f, 0.03f, 0.12f, st_.metal);
  }

  void towelRail(const Frame& f, float w, float zRail) {
    auto o = obj("towel", f);
    const float hx = w * 0.5f;
    o.tube(v3(-hx, 0.0f, zRail), v3(hx, 0.0f, zRail), 0.012f, 8, st_.metal);
    for (float sx : {-1.0f, 1.0f}) o.tube(v3(sx * (hx - 0.02f), -0.055f, zRail), v3(sx * (hx - 0.02f), 0.0f, zRail), 0.01f, 8, st_.metal);
    const float tw = hx - 0.06f, tl = uniform24(rng_, 0.35f, 0.55f);
    o.tube(v3(-tw, 0.0f, zRail), v3(tw, 0.0f, zRail), 0.022f, 10, st_.towel, 0.5f);
    o.box(0, 0.016f, zRail - tl, tw, 0.006f, tl, st_.towel, 0.5f);
    o.box(0, -0.016f, zRail - tl * 0.75f, tw, 0.006f, tl * 0.75f, st_.towel, 0.5f);
  }

  void towelStack(const Frame& f, float lx, float ly, float z, float hx, float hy) {
    auto o = obj("towel", f);
    const int n = uniformInt(rng_, 2, 4);
    for (int k = 0; k < n; ++k) {
      o.box(lx, ly, z + 0.045f * float(k), hx, hy, 0.04f, k % 2 == 0 ? st_.towel : st_.bedding, 0.5f);
      o.tube(v3(lx - hx, ly + hy, z + 0.045f * float(k) + 0.02f), v3(lx + hx, ly + hy, z + 0.045f * float(k) + 0.02f), 0.02f,
             8, k % 2 == 0 ? st_.towel : st_.bedding, 0.5f);
    }
  }

  void stool(const Frame& f, float h, int mat) {
    auto o = obj("stool", f);
    const float r = 0.17f;
    o.cyl(0, 0, h - 0.05f, r, 0.05f, 24, mat);
    for (int k = 0; k < 4; ++k) {
      const float a = kPi * 0.25f + kPi * 0.5f * float(k), c = std::cos(a), s = std::sin(a);
      o.tube(v3(c * 0.1f, s * 0.1f, h - 0.05f), v3(c * 0.16f, s * 0.16f, 0.014f), 0.014f, 8, st_.metal);
      const float b = a + kPi * 0.5f;
      o.tube(v3(c * 0.135f, s * 0.135f, 0.25f), v3(std::cos(b) * 0.135f, std::sin(b) * 0.135f, 0.25f), 0.008f, 6, st_.metal);
    }
  }

  void fridge(const Frame& f, float hx, float hy, float h) {
    auto o = obj("appliances", f);
    const int body = chance24(rng_, 0.5f) ? st_.metal : st_.ceramic;
    o.box(0, -0.025f, 0.02f, hx, hy - 0.025f, h - 0.02f, body);  // front at hy - 0.05
    o.box(0, hy - 0.055f, h * 0.62f, hx - 0.005f, 0.006f, 0.01f, st_.screen);
    for (float z : {h * 0.66f, h * 0.3f}) {
      o.tube(v3(-hx + 0.06f, hy - 0.013f, z), v3(-hx + 0.06f, hy - 0.013f, z + 0.3f), 0.012f, 10, st_.metal);
      for (float dz : {0.02f, 0.28f}) o.tube(v3(-hx + 0.06f, hy - 0.05f, z + dz), v3(-hx + 0.06f, hy - 0.013f, z + dz), 0.008f, 8, st_.metal);
    }
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.05f), 0, 0, 0.03f, 0.03f, 0.02f, st_.screen);
  }

  void washer(const Frame& f, float hx, float hy, float h) {
    auto o = obj("appliances", f);
    o.box(0, 0, 0, hx, hy - 0.02f, h, st_.ceramic);
    o.box(0, hy - 0.05f, h - 0.12f, hx - 0.01f, 0.03f, 0.1f, st_.metal);
    o.tube(v3(0, hy - 0.02f, h * 0.45f), v3(0, hy - 0.005f, h * 0.45f), 0.2f, 32, st_.metal);
    o.tube(v3(0, hy - 0.01f, h * 0.45f), v3(0, hy, h * 0.45f), 0.16f, 32, st_.windowGlass);
    for (int k = 0; k < 3; ++k) o.tube(v3(hx - 0.1f - 0.06f * float(k), hy - 0.02f, h - 0.07f), v3(hx - 0.1f - 0.06f * float(k), hy, h - 0.07f), 0.018f, 12, st_.screen);
  }

  void officeChair(const Frame& f) {
    auto o = obj("chair", f);
    for (int k = 0; k < 5; ++k) {
      const float a = 2.0f * kPi * float(k) / 5.0f + kPi * 0.5f;
      const float x = 0.28f * std::cos(a), y = 0.28f * std::sin(a);
      o.tube(v3(0, 0, 0.08f), v3(x, y, 0.06f), 0.018f, 8, st_.screen);
      o.ellipsoid(x, y, 0.03f, 0.03f, 0.03f, 0.03f, 10, 6, st_.screen);
    }
    o.cyl(0, 0, 0.08f, 0.03f, 0.35f, 16, st_.metal);
    o.box(0, 0, 0.43f, 0.25f, 0.24f, 0.08f, fabric_, 0.5f);
    o.tube(v3(0, -0.22f, 0.48f), v3(0, -0.26f, 0.62f), 0.02f, 10, st_.screen);
    o.box(0, -0.26f, 0.6f, 0.23f, 0.04f, 0.45f, fabric_, 0.5f);
    for (float sx : {-1.0f, 1.0f}) {
      o.tube(v3(sx * 0.24f, 0.0f, 0.5f), v3(sx * 0.24f, 0.0f, 0.66f), 0.015f, 8, st_.screen);
      o.box(sx * 0.24f, 0.02f, 0.66f, 0.03f, 0.13f, 0.03f, st_.screen);
    }
  }

  void monitor(const Frame& f, float z, float w) {
    auto o = obj("tv_monitor", f);
    o.box(0, -0.08f, z, 0.12f, 0.09f, 0.015f, st_.screen);
    o.tube(v3(0, -0.1f, z), v3(0, -0.1f, z + 0.15f), 0.015f, 10, st_.metal);
    o.box(0, -0.07f, z + 0.1f, w * 0.5f, 0.015f, w * 0.58f, st_.screen);
  }

  void keyboard(const Frame& f, float ly, float z) {
    auto o = obj("objects", f);
    o.box(0, ly, z, 0.22f, 0.07f, 0.02f, st_.screen);
    o.box(0.32f, ly, z, 0.035f, 0.055f, 0.025f, st_.screen);
  }

  void bench(const Frame& f, float hx, float hy, float h) {
    auto o = obj("seating", f);
    o.box(0, 0, h - 0.05f, hx, hy, 0.05f, wood_);
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.05f), 0, 0, 0.025f, hy - 0.02f, h - 0.05f, wood_);
    if (chance24(rng_, 0.5f)) o.box(0, 0, h, hx - 0.03f, hy - 0.02f, 0.05f, fabric_, 0.5f);
  }

  void pouf(const Frame& f, float r, float h) {
    auto o = obj("seating", f);
    o.cyl(0, 0, 0, r, h - 0.04f, 32, fabric(), 0.5f);
    o.ellipsoid(0, 0, h - 0.04f, r, r, 0.04f, 32, 4, fabric_, 0.5f, 0.0f, kPi * 0.5f);
  }

  void basket(const Frame& f, float lx, float ly, float z, float r, float h) {
    auto o = obj("objects", f);
    o.frustum(lx, ly, z, r * 0.85f, r, h, 24, chance24(rng_, 0.5f) ? st_.lightWood : accent());
    o.ellipsoid(lx, ly, z + h, r * 0.9f, r * 0.9f, 0.05f, 16, 4, st_.bedding, 0.5f, 0.0f, kPi * 0.5f);
  }

  void storageBoxes(const Frame& f, float lx, float ly, float z, float hx, float hy, int n, float maxH) {
    auto o = obj("objects", f);
    const float w = 2.0f * hx / float(n);
    for (int k = 0; k < n; ++k) {
      const float bh = std::min(maxH, uniform24(rng_, 0.15f, 0.28f));
      o.box(lx - hx + w * (float(k) + 0.5f), ly, z, w * 0.5f - 0.02f, hy, bh, accent(), 0.5f);
    }
  }

  /// Coat hooks on a wall with coats hanging (furniture + clothes).
  void coatHooks() {
    const float w = uniform24(rng_, 0.6f, 1.0f);
    if (H() < 2.1f) return;
    WallSpec s;
    s.hx = w * 0.5f;
    s.hy = 0.15f;
    s.z0 = 0.75f;
    s.z1 = 1.8f;
    s.gap = 0.002f;
    s.mount = Mount::Wall;
    auto slot = place(s);
    if (!slot) return;
    const Frame& f = slot->frame;
    const int hooks = std::max(2, int(w / 0.2f));
    {
      auto o = obj("furniture", f);
      o.box(0, -0.13f, 1.6f, w * 0.5f, 0.015f, 0.12f, wood_);
      for (int k = 0; k < hooks; ++k) {
        const float x = -w * 0.5f + w * (float(k) + 0.5f) / float(hooks);
        o.tube(v3(x, -0.12f, 1.65f), v3(x, -0.04f, 1.69f), 0.008f, 8, st_.metal);
      }
    }
    auto o = obj("clothes", f);
    for (int k = 0; k < hooks; ++k) {
      if (!chance24(rng_, 0.7f)) continue;
      const float x = -w * 0.5f + w * (float(k) + 0.5f) / float(hooks);
      const float len = uniform24(rng_, 0.6f, 0.85f);
      o.ellipsoid(x, -0.04f, 1.66f - len * 0.5f, 0.09f, 0.07f, len * 0.5f, 12, 8, accent(), 0.5f);
    }
  }

  void hangingClothes(ObjectBuilder& o, float x0, float x1, float ly, float zRod) {
    float x = x0 + 0.04f;
    while (x < x1 - 0.04f) {
      const float t = uniform24(rng_, 0.03f, 0.07f), len = uniform24(rng_, 0.55f, 1.0f), w = uniform24(rng_, 0.19f, 0.23f);
      if (x + t > x1 - 0.02f) break;
      o.tube(v3(x + t * 0.5f, ly, zRod - 0.01f), v3(x + t * 0.5f, ly, zRod - 0.06f), 0.005f, 6, st_.metal);
      o.box(x + t * 0.5f, ly, zRod - 0.06f - len, t * 0.5f, w, len, accent(), 0.5f);
      x += t + uniform24(rng_, 0.005f, 0.04f);
    }
  }

  /// A closet system: shelving with a rail of hanging clothes and boxes on the top shelf.
  void closetUnit(const Slot& s, float hx, float hy, float h) {
    const Frame& f = s.frame;
    const float zRod = std::min(h - 0.15f, 1.75f);
    {
      auto o = obj("shelving", f);
      for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.01f), 0, 0, 0.01f, hy, h, wood_);
      o.box(0, 0, zRod + 0.07f, hx - 0.02f, hy, 0.02f, wood_);
      o.box(0, 0, h - 0.02f, hx - 0.02f, hy, 0.02f, wood_);
      o.tube(v3(-hx + 0.02f, 0, zRod), v3(hx - 0.02f, 0, zRod), 0.013f, 10, st_.metal);
    }
    {
      auto o = obj("clothes", f);
      hangingClothes(o, -hx + 0.02f, hx - 0.02f, 0.0f, zRod);
    }
    if (h - zRod > 0.25f) {
      storageBoxes(f, 0, 0, zRod + 0.09f, hx - 0.05f, hy - 0.05f, std::max(1, int(hx / 0.25f)), h - zRod - 0.1f);
    }
  }

  void deskLamp(const Frame& f, float lx, float ly, float z) {
    auto o = obj("lighting", f);
    o.cyl(lx, ly, z, 0.07f, 0.02f, 16, accent_);
    o.tube(v3(lx, ly, z + 0.02f), v3(lx + 0.05f, ly + 0.05f, z + 0.3f), 0.01f, 8, accent_);
    o.tube(v3(lx + 0.05f, ly + 0.05f, z + 0.3f), v3(lx + 0.1f, ly + 0.18f, z + 0.38f), 0.01f, 8, accent_);
    o.frustum(lx + 0.1f, ly + 0.2f, z + 0.26f, 0.08f, 0.03f, 0.1f, 16, accent_);
  }

  // ---- rooms ----

  void bedroom() {
    const bool dbl = minSide() >= 2.9f && chance24(rng_, 0.8f);
    float bw = dbl ? uniform24(rng_, 1.4f, 1.8f) : uniform24(rng_, 0.9f, 1.05f);
    const float bl = uniform24(rng_, 1.95f, 2.1f);
    bool placedBed = false;
    for (int attempt = 0; attempt < 3 && !placedBed; ++attempt) {
      for (bool stands : {true, false}) {
        WallSpec s;
        s.hx = bw * 0.5f + (stands ? 0.52f : 0.03f);
        s.hy = bl * 0.5f + 0.04f;
        s.z1 = 1.2f;
        s.mount = Mount::Low;
        s.pref = WallSpec::Center;
        s.longestFirst = false;
        auto slot = planner_.findWall(s, rng_);
        if (!slot) continue;
        // Asymmetric group (one nightstand): keep the bed centred in its slot anyway.
        planner_.occupy(slot->foot, 0, 1.2f, Mount::Low);
        bed(*slot, bw, bl, stands);
        pictureAbove(*slot, 1.3f, bw);
        placedBed = true;
        break;
      }
      bw = std::max(0.9f, bw - 0.4f);
    }
    // Wardrobe.
    if (chance24(rng_, 0.8f)) {
      const float w = uniform24(rng_, 0.9f, 1.6f), h = std::min(uniform24(rng_, 1.9f, 2.2f), H() - 0.1f);
      if (auto s = placeSimple(w * 0.5f, 0.31f, h, Mount::Tall, WallSpec::Corner)) {
        cabinet(s->frame, w * 0.5f, 0.31f, h, w > 1.2f ? 3 : 2, wood_);
      }
    }
    // Dresser with a mirror or a plant on it.
    if (chance24(rng_, 0.65f)) {
      const float w = uniform24(rng_, 0.8f, 1.2f), h = uniform24(rng_, 0.75f, 0.9f);
      if (auto s = placeSimple(w * 0.5f, 0.24f, h, Mount::Low)) {
        chest(s->frame, w * 0.5f, 0.24f, h, 3, 2, wood_);
        if (chance24(rng_, 0.5f)) mirrorAbove(*s, h + 0.2f, std::min(w, 0.8f), 0.7f);
        else pictureAbove(*s, h + 0.35f, w);
        if (chance24(rng_, 0.5f)) plant(s->frame.shifted(w * 0.5f - 0.15f, 0), h, 0.35f, 0.14f);
        else vase(s->frame, -w * 0.3f, 0, h);
      }
    }
    if (area() > 11.0f && chance24(rng_, 0.5f)) deskCorner();
    if (chance24(rng_, 0.4f)) {
      const float w = uniform24(rng_, 0.6f, 1.0f), h = std::min(uniform24(rng_, 1.2f, 1.8f), H() - 0.1f);
      if (auto s = placeSimple(w * 0.5f, 0.16f, h, Mount::Tall)) bookcase(s->frame, w * 0.5f, 0.16f, h, wood_);
    }
    if (chance24(rng_, 0.4f)) {
      if (auto s = placeSimple(0.4f, 0.4f, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.05f)) armchair(s->frame, 0.4f, 0.4f, fabric_);
    }
    if (chance24(rng_, 0.5f)) floorPlant();
    if (chance24(rng_, 0.4f)) {
      if (auto s = placeSimple(0.2f, 0.2f, 0.5f, Mount::Low, WallSpec::Corner)) basket(s->frame, 0, 0, 0, 0.18f, 0.45f);
    }
    picture();
    if (chance24(rng_, 0.5f)) picture();
    ceilingLamps(1);
    if (chance24(rng_, 0.8f)) curtains();
  }

  void deskCorner() {
    const float w = uniform24(rng_, 1.0f, 1.5f), d = uniform24(rng_, 0.55f, 0.7f);
    WallSpec s;
    s.hx = w * 0.5f;
    s.hy = (d + 0.55f) * 0.5f;  // desk and the chair in front of it
    s.z1 = 1.3f;
    s.mount = Mount::Low;
    auto slot = place(s);
    if (!slot) return;
    const Frame desk = slot->frame.shifted(0, -s.hy + d * 0.5f);
    table(desk, w * 0.5f, d * 0.5f, 0.75f, wood_, false);
    monitor(desk, 0.75f, uniform24(rng_, 0.45f, 0.6f));
    keyboard(desk, 0.12f, 0.75f);
    if (chance24(rng_, 0.6f)) deskLamp(desk, w * 0.5f - 0.2f, -d * 0.5f + 0.1f, 0.75f);
    if (w > 1.2f && chance24(rng_, 0.5f)) bookStack(desk, -w * 0.5f + 0.2f, -d * 0.5f + 0.14f, 0.75f);
    Frame chairF = slot->frame.shifted(0, s.hy - 0.32f);
    chairF = Frame::quarter(chairF.x, chairF.y, chairF.z, int(std::lround(slot->frame.yaw / (kPi * 0.5f))) + 2);
    officeChair(chairF);
  }

  void bathroom() {
    const float longSide = maxSide();
    const bool tub = longSide >= 2.2f && chance24(rng_, 0.6f);
    bool wet = false;
    if (tub) {
      const float l = uniform24(rng_, 1.5f, 1.75f), w = uniform24(rng_, 0.7f, 0.8f);
      if (auto s = placeSimple(l * 0.5f, w * 0.5f, 0.75f, Mount::Low, WallSpec::Corner, 0, 0.01f)) {
        bathtub(s->frame, l * 0.5f, w * 0.5f);
        wet = true;
        if (chance24(rng_, 0.5f)) mirrorOnWall(1.1f, 0.5f, 0.6f);
      }
    }
    if (!wet || (area() > 8.0f && chance24(rng_, 0.5f))) {
      const float side = uniform24(rng_, 0.8f, 1.0f);
      WallSpec s;
      s.hx = side * 0.5f;
      s.hy = side * 0.5f;
      s.z1 = 2.0f;
      s.gap = 0.01f;
      s.mount = Mount::Tall;
      s.pref = WallSpec::Corner;
      if (auto slot = place(s)) {
        const float len = planner_.wallLength(slot->wall);
        const int corner = slot->t - s.hx < 0.1f ? -1 : (len - slot->t - s.hx < 0.1f ? 1 : 0);
        shower(*slot, s.hx, s.hy, corner);
      }
    }
    if (auto s = placeSimple(0.2f, 0.36f, 0.85f, Mount::Low, WallSpec::Any, 0, 0.01f)) toilet(s->frame);
    {
      const float w = uniform24(rng_, 0.6f, 1.2f);
      if (auto s = placeSimple(w * 0.5f, 0.25f, 1.05f, Mount::Low, WallSpec::Any, 0, 0.01f)) {
        vanity(*s, w * 0.5f, 0.25f);
        if (w > 0.7f) bottles(s->frame, -w * 0.5f + 0.07f, -0.15f, 0.85f, uniformInt(rng_, 1, 3));
        mirrorAbove(*s, 1.1f, std::min(w, uniform24(rng_, 0.5f, 0.9f)), 0.75f);
      }
    }
    for (int k = 0, n = uniformInt(rng_, 1, 2); k < n; ++k) {
      const float w = uniform24(rng_, 0.45f, 0.7f);
      WallSpec s;
      s.hx = w * 0.5f;
      s.hy = 0.06f;
      s.z0 = 0.6f;
      s.z1 = 1.25f;
      s.gap = 0.002f;
      s.mount = Mount::Wall;
      if (auto slot = place(s)) towelRail(slot->frame, w, 1.2f);
    }
    if (chance24(rng_, 0.6f)) {
      if (auto s = placeSimple(0.22f, 0.17f, 1.6f, Mount::Tall, WallSpec::Corner)) {
        bookcaseShelvesWithTowels(*s, 0.22f, 0.17f, 1.6f);
      }
    }
    if (chance24(rng_, 0.4f)) {
      if (auto s = placeSimple(0.17f, 0.17f, 0.45f, Mount::Low, WallSpec::Corner)) basket(s->frame, 0, 0, 0, 0.15f, 0.4f);
    }
    if (chance24(rng_, 0.3f)) floorPlant();
    ceilingLamps(1);
  }

  void bookcaseShelvesWithTowels(const Slot& s, float hx, float hy, float h) {
    const Frame& f = s.frame;
    {
      auto o = obj("shelving", f);
      for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.01f), 0, 0, 0.01f, hy, h, st_.paintedWood);
      for (int k = 0; k < 4; ++k) o.box(0, 0, 0.05f + (h - 0.07f) * float(k) / 3.0f, hx - 0.02f, hy, 0.02f, st_.paintedWood);
    }
    towelStack(f, 0, 0, 0.07f, hx - 0.04f, hy - 0.04f);
    towelStack(f, 0, 0, 0.05f + (h - 0.07f) / 3.0f + 0.02f, hx - 0.04f, hy - 0.04f);
    auto o = obj("objects", f);  // bottles
    for (int k = 0; k < 3; ++k) {
      o.cyl(-hx + 0.08f + 0.1f * float(k), 0, 0.05f + (h - 0.07f) * 2.0f / 3.0f + 0.02f, 0.03f, uniform24(rng_, 0.12f, 0.2f), 12, accent());
    }
  }

  void toiletRoom() {
    if (auto s = placeSimple(0.2f, 0.36f, 0.85f, Mount::Low, WallSpec::Center, 0, 0.01f)) toilet(s->frame);
    if (auto s = placeSimple(0.26f, 0.22f, 1.0f, Mount::Low, WallSpec::Any, 0, 0.01f)) {
      pedestalSink(s->frame);
      mirrorAbove(*s, 1.15f, 0.45f, 0.6f);
    }
    WallSpec s;
    s.hx = 0.2f;
    s.hy = 0.06f;
    s.z0 = 0.6f;
    s.z1 = 1.25f;
    s.gap = 0.002f;
    s.mount = Mount::Wall;
    if (auto slot = place(s)) towelRail(slot->frame, 0.4f, 1.2f);
    if (chance24(rng_, 0.5f)) picture();
    ceilingLamps(1);
  }

  void kitchen() {
    const float hc = H();
    const float depth = 0.62f, topZ = 0.9f, back = 0.035f;  // the run stands `back` behind its slot's centre
    // The counter run, as long as a wall allows.
    std::optional<Slot> run;
    int n = 0;
    for (int segs = std::min(7, int((maxSide() - 0.1f) / 0.6f)); segs >= 3 && !run; --segs) {
      WallSpec s;
      s.hx = 0.3f * float(segs);
      s.hy = depth * 0.5f + back;
      s.z1 = topZ + 0.45f;  // with what stands on it
      s.gap = 0.01f;
      s.mount = Mount::Low;
      s.pref = WallSpec::Corner;
      s.longestFirst = true;
      run = place(s);
      n = segs;
    }
    if (run) {
      const Frame f = run->frame.shifted(0, -back);
      const float hx = 0.3f * float(n);
      const int stove = uniformInt(rng_, 1, n - 1), sinkAt = (stove + uniformInt(rng_, 1, n - 1)) % n;
      const int dish = (n >= 5 && chance24(rng_, 0.6f)) ? (sinkAt + 1 < n && sinkAt + 1 != stove ? sinkAt + 1 : -1) : -1;
      const int cabMat = chance24(rng_, 0.5f) ? st_.paintedWood : wood_;
      for (int k = 0; k < n; ++k) {
        const Frame seg = f.shifted(-hx + 0.3f + 0.6f * float(k), 0);
        if (k == stove) {
          auto o = obj("appliances", seg);
          o.box(0, -0.01f, 0.08f, 0.295f, depth * 0.5f - 0.01f, topZ - 0.12f, st_.metal);
          o.box(0, depth * 0.5f - 0.005f, 0.15f, 0.25f, 0.006f, 0.45f, st_.screen);
          o.tube(v3(-0.22f, depth * 0.5f + 0.03f, 0.65f), v3(0.22f, depth * 0.5f + 0.03f, 0.65f), 0.012f, 10, st_.metal);
          for (int b = 0; b < 4; ++b) {
            o.tube(v3(-0.2f + 0.13f * float(b), depth * 0.5f - 0.005f, 0.74f), v3(-0.2f + 0.13f * float(b), depth * 0.5f + 0.02f, 0.74f),
                   0.018f, 12, st_.screen);
          }
          o.box(0, 0, topZ + 0.04f, 0.29f, 0.27f, 0.008f, st_.screen);
          for (int b = 0; b < 4; ++b) {
            o.cyl((b % 2 == 0 ? -0.13f : 0.13f), (b < 2 ? -0.12f : 0.12f), topZ + 0.048f, b == 0 ? 0.1f : 0.08f, 0.006f, 24,
                  st_.metal);
          }
        } else if (k == dish) {
          auto o = obj("appliances", seg);
          o.box(0, -0.01f, 0.08f, 0.295f, depth * 0.5f - 0.01f, topZ - 0.08f, st_.metal);
          o.tube(v3(-0.2f, depth * 0.5f + 0.02f, topZ - 0.1f), v3(0.2f, depth * 0.5f + 0.02f, topZ - 0.1f), 0.01f, 8, st_.metal);
        } else {
          cabinet(seg, 0.3f, depth * 0.5f, topZ, 1, cabMat);
        }
        if (k == stove && chance24(rng_, 0.6f)) pots(seg, topZ + 0.054f);
      }
      {
        auto o = obj("counter", f);
        o.box(0, 0.01f, topZ, hx, depth * 0.5f - 0.01f, 0.04f, st_.counterTop);
        o.box(0, -depth * 0.5f + 0.01f, topZ + 0.04f, hx, 0.01f, 0.1f, st_.counterTop);
      }
      {
        const Frame seg = f.shifted(-hx + 0.3f + 0.6f * float(sinkAt), 0);
        auto o = obj("sink", seg);
        o.box(0, 0.02f, topZ + 0.04f, 0.25f, 0.2f, 0.004f, st_.metal);
        o.box(0, 0.02f, topZ + 0.044f, 0.21f, 0.16f, 0.002f, st_.screen);
        faucet(o, 0, -depth * 0.5f + 0.08f, topZ + 0.04f, 0.15f);
      }
      // Things on the counter.
      std::vector<int> freeSegs;
      for (int k = 0; k < n; ++k) {
        if (k != stove && k != sinkAt) freeSegs.push_back(k);
      }
      shuffleVector(rng_, freeSegs);
      if (!freeSegs.empty() && chance24(rng_, 0.7f)) {
        const Frame seg = f.shifted(-hx + 0.3f + 0.6f * float(freeSegs[0]), 0);
        auto o = obj("appliances", seg);
        o.box(0, -0.05f, topZ + 0.04f, 0.25f, 0.18f, 0.28f, chance24(rng_, 0.5f) ? st_.metal : st_.ceramic);
        o.box(-0.04f, 0.13f, topZ + 0.08f, 0.17f, 0.004f, 0.2f, st_.screen);
      }
      if (freeSegs.size() > 2 && chance24(rng_, 0.6f)) fruitBowl(f.shifted(-hx + 0.3f + 0.6f * float(freeSegs[2]), 0), 0, 0.02f, topZ + 0.04f);
      if (freeSegs.size() > 1) {
        const Frame seg = f.shifted(-hx + 0.3f + 0.6f * float(freeSegs[1]), 0);
        if (chance24(rng_, 0.5f)) {
          plant(seg, topZ + 0.04f, 0.3f, 0.14f);
        } else {
          auto o = obj("objects", seg);  // a kettle
          o.frustum(0, 0, topZ + 0.04f, 0.09f, 0.07f, 0.2f, 20, accent_);
          o.tube(v3(0.07f, 0, topZ + 0.2f), v3(0.13f, 0, topZ + 0.12f), 0.012f, 8, accent_);
        }
      }
      // Upper cabinets and the hood.
      if (hc >= 2.3f) {
        const float z0 = 1.45f, z1 = std::min(2.2f, hc - 0.05f);
        for (int k = 0; k < n; ++k) {
          const float t = run->t - hx + 0.3f + 0.6f * float(k);
          const Frame uf = planner_.wallFrame(run->wall, t, 0.17f, 0.01f);
          const Rect foot = uf.foot(0, 0, 0.3f, 0.17f);
          if (k == stove) {
            if (!planner_.fits(foot, z0 - 0.1f, hc, Mount::Wall)) continue;
            planner_.occupy(foot, z0 - 0.1f, hc, Mount::Wall);
            auto o = obj("appliances", uf);
            o.box(0, 0.03f, z0 + 0.15f, 0.3f, 0.14f, 0.1f, st_.metal);
            o.box(0, -0.05f, z0 + 0.25f, 0.12f, 0.1f, hc - z0 - 0.25f, st_.metal);
            continue;
          }
          if (!planner_.fits(foot, z0, z1, Mount::Wall)) continue;
          planner_.occupy(foot, z0, z1, Mount::Wall);
          cabinet(uf, 0.3f, 0.17f, z1 - z0, 1, cabMat, z0, false);
        }
      }
      // The fridge at one end of the run, else anywhere.
      const float fw = uniform24(rng_, 0.6f, 0.8f), fh = std::min(uniform24(rng_, 1.7f, 1.9f), hc - 0.1f);
      WallSpec s;
      s.hx = fw * 0.5f;
      s.hy = 0.34f;
      s.z1 = fh;
      s.gap = 0.02f;
      s.mount = Mount::Tall;
      s.pref = WallSpec::Near;
      s.wall = run->wall;
      s.nearT = run->t + hx + fw * 0.5f + 0.03f;
      auto fs = place(s);
      if (!fs) {
        s.wall = -1;
        s.pref = WallSpec::Corner;
        fs = place(s);
      }
      if (fs) fridge(fs->frame, s.hx, s.hy, fh);
    }
    // An island with stools, or a small table with chairs.
    const Rect& in = room_.interior;
    const float cx = (in.x0 + in.x1) * 0.5f, cy = (in.y0 + in.y1) * 0.5f;
    if (minSide() >= 3.4f && chance24(rng_, 0.7f)) {
      const float iw = uniform24(rng_, 1.2f, 1.8f), id = 0.8f;
      const bool alongX = (in.x1 - in.x0) >= (in.y1 - in.y0);
      const int q = alongX ? 0 : 1;
      if (auto s = planner_.findFree(cx, cy, iw * 0.5f, id * 0.5f + 0.3f, q, 1.0f, maxSide() * 0.35f)) {
        planner_.occupy(s->foot, 0, 1.0f, Mount::Low);
        const Frame island = s->frame.shifted(0, -0.3f);
        cabinet(island, iw * 0.5f - 0.05f, id * 0.5f - 0.1f, topZ, std::max(1, int(iw / 0.6f)), wood_);
        {
          auto o = obj("counter", island);
          o.box(0, 0.1f, topZ, iw * 0.5f, id * 0.5f, 0.04f, st_.counterTop);
        }
        const int stools = std::max(2, int(iw / 0.55f));
        for (int k = 0; k < stools; ++k) {
          const float x = -iw * 0.5f + iw * (float(k) + 0.5f) / float(stools);
          stool(s->frame.shifted(x, id * 0.5f + 0.08f), 0.68f, chance24(rng_, 0.5f) ? wood_ : accent_);
        }
        ceilingLamp(s->frame.x, s->frame.y, true, std::min(0.7f, std::max(0.15f, hc - 2.1f)));
      }
    } else if (area() >= 9.0f && chance24(rng_, 0.6f)) {
      diningSet(cx, cy, 0.8f, 1.0f, 2);
    }
    if (chance24(rng_, 0.4f)) floorPlant();
    if (chance24(rng_, 0.3f)) picture();
    if (chance24(rng_, 0.5f)) wallClock();
    ceilingLamps(area() > 14.0f ? 2 : 1);
  }

  /// A table with chairs around it, searched from (x, y) outwards; else a table against a
  /// wall with chairs on its free sides. Table widths maxW down to minW.
  bool diningSet(float x, float y, float minW, float maxW, int minChairs) {
    const Rect& in = room_.interior;
    const bool alongX = (in.x1 - in.x0) >= (in.y1 - in.y0);
    const int q = alongX ? 0 : 1;
    const bool round = chance24(rng_, 0.25f);
    for (float w = maxW; w >= minW - 1e-3f; w -= 0.2f) {
      const float d = round ? w : std::max(0.8f, std::min(1.0f, w * 0.55f));
      const float hx = w * 0.5f + 0.5f, hy = d * 0.5f + 0.5f;  // chairs pulled out
      auto s = planner_.findFree(x, y, hx, hy, q, 1.0f, maxSide() * 0.4f);
      if (!s) s = planner_.findFree(x, y, hx, hy, (q + 1) % 2, 1.0f, maxSide() * 0.4f);  // turned
      if (!s) continue;
      planner_.occupy(s->foot, 0, 1.0f, Mount::Low);
      const int perSide = round ? 1 : std::max(1, int(w / 0.6f));
      seatTable(s->frame, w, d, round, perSide, true, w >= 1.6f || round || perSide * 2 < minChairs + 1);
      return true;
    }
    for (float w = std::max(minW, std::min(1.4f, maxW)); w >= minW - 1e-3f; w -= 0.2f) {
      const float d = 0.8f;
      WallSpec spec;
      spec.hx = w * 0.5f + 0.45f;
      spec.hy = (d + 0.5f) * 0.5f;
      spec.z1 = 1.0f;
      spec.mount = Mount::Low;
      spec.pref = WallSpec::Center;
      auto s = place(spec);
      if (!s) continue;
      const Frame f = s->frame.shifted(0, -spec.hy + d * 0.5f + 0.03f);
      seatTable(f, w, d, false, std::max(1, int(w / 0.6f)), false, true);
      return true;
    }
    return false;
  }

  /// The table of size w x d at f with chairs: `perSide` on the front (+y) side, as many on
  /// the back when `back`, one at each end when `ends`; places set, a bowl or vase.
  void seatTable(const Frame& f, float w, float d, bool round, int perSide, bool back, bool ends) {
    table(f, w * 0.5f, d * 0.5f, 0.76f, wood_, round);
    std::vector<std::pair<Frame, int>> seats;
    for (int k = 0; k < perSide; ++k) {
      const float cx = -w * 0.5f + w * (float(k) + 0.5f) / float(perSide);
      if (back) seats.push_back({f.shifted(cx, -d * 0.5f - 0.2f), 0});
      seats.push_back({f.shifted(cx, d * 0.5f + 0.2f), 2});
    }
    if (ends) {
      seats.push_back({f.shifted(-w * 0.5f - 0.2f, 0), 3});
      seats.push_back({f.shifted(w * 0.5f + 0.2f, 0), 1});
    }
    const bool cushion = chance24(rng_, 0.5f);
    const int chairMat = chance24(rng_, 0.7f) ? wood_ : otherWood_;
    const int fq = int(std::lround(f.yaw / (kPi * 0.5f)));
    std::vector<std::array<float, 4>> places;
    for (const auto& [sf, dq] : seats) {
      chair(Frame::quarter(sf.x, sf.y, sf.z, fq + dq), chairMat, cushion);
      // The place in table coordinates: 0.16 m in from the edge the chair faces.
      static const float kDx[4] = {0, -1, 0, 1}, kDy[4] = {1, 0, -1, 0};
      const float dx = kDx[dq], dy = kDy[dq];
      const float px = dx != 0 ? -dx * (w * 0.5f - 0.16f) : (sf.x - f.x) * f.c + (sf.y - f.y) * f.s;
      const float py = dy != 0 ? -dy * (d * 0.5f - 0.16f) : 0.0f;
      places.push_back({px, py, dx, dy});
    }
    if (!round && chance24(rng_, 0.5f)) tableSettings(f, places, 0.76f);
    if (chance24(rng_, 0.5f)) fruitBowl(f, 0, 0, 0.76f);
    else if (chance24(rng_, 0.6f)) vase(f, 0, 0, 0.76f);
  }

  void livingRoom(bool family) {
    // Sofa against the longest free wall, the TV opposite, a coffee table between.
    const float sw = std::min(uniform24(rng_, 1.8f, 2.4f), maxSide() - 0.8f), sd = uniform24(rng_, 0.85f, 0.95f);
    std::optional<Slot> sofaSlot;
    if (sw >= 1.4f) {
      WallSpec s;
      s.hx = sw * 0.5f;
      s.hy = sd * 0.5f;
      s.z1 = 0.85f;
      s.mount = Mount::Low;
      s.pref = WallSpec::Center;
      s.longestFirst = true;
      sofaSlot = place(s);
    }
    if (sofaSlot) {
      sofa(sofaSlot->frame, sw, sd, fabric_);
      pictureAbove(*sofaSlot, 1.25f, sw * 0.6f);
      // Coffee table.
      const float cw = uniform24(rng_, 0.9f, 1.2f), cd = uniform24(rng_, 0.5f, 0.6f);
      const Frame cf = sofaSlot->frame.shifted(0, sd * 0.5f + 0.4f + cd * 0.5f);
      const Rect foot = cf.foot(0, 0, cw * 0.5f, cd * 0.5f);
      if (planner_.fits(foot, 0, 0.45f, Mount::Low)) {
        planner_.occupy(foot, 0, 0.45f, Mount::Low);
        table(cf, cw * 0.5f, cd * 0.5f, 0.42f, otherWood_, false, true);
        if (chance24(rng_, 0.5f)) bookStack(cf, -cw * 0.25f, 0, 0.42f);
        else vase(cf, cw * 0.2f, 0, 0.42f);
      }
      // Floor lamp beside the sofa.
      if (chance24(rng_, 0.6f)) {
        WallSpec s;
        s.hx = 0.23f;
        s.hy = 0.23f;
        s.z1 = 1.6f;
        s.gap = 0.05f;
        s.mount = Mount::Tall;
        s.pref = WallSpec::Near;
        s.wall = sofaSlot->wall;
        s.nearT = sofaSlot->t + (chance24(rng_, 0.5f) ? 1.0f : -1.0f) * (sw * 0.5f + 0.3f);
        if (auto l = place(s)) floorLamp(l->frame);
      }
      // TV on a stand (or on the wall) opposite the sofa.
      const int opposite = (sofaSlot->wall + 2) % 4;
      const float t = planner_.alongT(opposite, sofaSlot->frame.x, sofaSlot->frame.y);
      const float stw = uniform24(rng_, 1.2f, 1.8f);
      WallSpec s;
      s.hx = stw * 0.5f;
      s.hy = 0.22f;
      s.z1 = 1.4f;
      s.mount = Mount::Low;
      s.pref = WallSpec::Near;
      s.nearT = t;
      s.wall = opposite;
      if (auto ts = place(s)) {
        {
          auto o = obj("furniture", ts->frame);
          o.box(0, 0, 0.05f, stw * 0.5f, 0.22f, 0.4f, otherWood_);
          for (float sx : {-1.0f, 1.0f}) o.box(sx * (stw * 0.5f - 0.04f), 0, 0, 0.03f, 0.2f, 0.05f, otherWood_);
          o.box(0, 0.21f, 0.1f, stw * 0.5f - 0.04f, 0.008f, 0.3f, wood_);
        }
        tv(ts->frame, std::min(stw - 0.1f, uniform24(rng_, 0.9f, 1.3f)), 0.45f, true);
        if (chance24(rng_, 0.5f)) plant(ts->frame.shifted(stw * 0.5f - 0.15f, 0), 0.45f, 0.35f, 0.12f);
      } else {
        WallSpec w;
        w.hx = 0.6f;
        w.hy = 0.04f;
        w.z0 = 0.95f;
        w.z1 = 1.7f;
        w.gap = 0.002f;
        w.mount = Mount::Wall;
        w.pref = WallSpec::Near;
        w.nearT = t;
        w.wall = opposite;
        if (auto ws = place(w)) tv(ws->frame.shifted(0, 0.015f), 1.2f, 1.0f, false);
      }
    }
    // Fireplace.
    if (chance24(rng_, family ? 0.2f : 0.65f)) {
      const float w = uniform24(rng_, 1.3f, 1.8f), d = 0.42f, h = uniform24(rng_, 1.05f, 1.25f);
      if (auto s = placeSimple(w * 0.5f + 0.02f, d * 0.5f + 0.12f, h, Mount::Tall, WallSpec::Center)) {
        fireplace(*s, w, d, h);
        pictureAbove(*s, h + 0.25f, w * 0.7f);
      }
    }
    // Armchairs.
    for (int k = 0, n = uniformInt(rng_, 1, 2); k < n; ++k) {
      if (auto s = placeSimple(0.42f, 0.42f, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.05f)) armchair(s->frame, 0.42f, 0.42f, fabric());
    }
    if (chance24(rng_, 0.6f)) {
      const float w = uniform24(rng_, 0.8f, 1.4f), h = std::min(uniform24(rng_, 1.6f, 2.1f), H() - 0.1f);
      if (auto s = placeSimple(w * 0.5f, 0.18f, h, Mount::Tall)) bookcase(s->frame, w * 0.5f, 0.18f, h, wood_);
    }
    if (family || chance24(rng_, 0.3f)) {
      if (auto s = placeSimple(0.28f, 0.28f, 0.45f, Mount::Low, WallSpec::Any, 0, 0.1f)) pouf(s->frame, 0.27f, 0.42f);
    }
    if (chance24(rng_, 0.5f)) {
      if (auto s = placeSimple(0.25f, 0.25f, 0.6f, Mount::Low, WallSpec::Corner, 0, 0.05f)) {
        table(s->frame, 0.25f, 0.25f, 0.55f, otherWood_, true);
        tableLamp(s->frame, 0.55f);
      }
    }
    floorPlant();
    if (chance24(rng_, 0.6f)) floorPlant();
    picture();
    if (chance24(rng_, 0.6f)) picture();
    if (chance24(rng_, 0.3f)) wallClock();
    ceilingLamps(area() > 20.0f ? 2 : 1);
    if (chance24(rng_, 0.8f)) curtains();
  }

  void diningRoom() {
    const Rect& in = room_.interior;
    diningSet((in.x0 + in.x1) * 0.5f, (in.y0 + in.y1) * 0.5f, 0.8f, std::min(1.8f, maxSide() - 2.0f), 4);
    if (chance24(rng_, 0.7f)) {
      const float w = uniform24(rng_, 1.2f, 1.8f), h = uniform24(rng_, 0.75f, 0.9f);
      if (auto s = placeSimple(w * 0.5f, 0.23f, h, Mount::Low)) {
        cabinet(s->frame, w * 0.5f, 0.23f, h, w > 1.5f ? 3 : 2, otherWood_);
        if (chance24(rng_, 0.6f)) vase(s->frame, -w * 0.3f, 0, h);
        pictureAbove(*s, h + 0.35f, w);
      }
    }
    if (chance24(rng_, 0.4f)) {
      const float w = uniform24(rng_, 0.8f, 1.1f), h = std::min(1.9f, H() - 0.1f);
      if (auto s = placeSimple(w * 0.5f, 0.2f, h, Mount::Tall, WallSpec::Corner)) bookcase(s->frame, w * 0.5f, 0.2f, h, otherWood_);
    }
    floorPlant();
    picture();
    if (chance24(rng_, 0.4f)) wallClock();
    ceilingLamps(1);
    if (chance24(rng_, 0.7f)) curtains();
  }

  void hallway() {
    if (minSide() >= 1.2f && chance24(rng_, 0.6f)) {
      const float w = uniform24(rng_, 0.8f, 1.2f);
      if (auto s = placeSimple(w * 0.5f, 0.16f, 0.8f, Mount::Low)) {
        table(s->frame, w * 0.5f, 0.16f, 0.78f, wood_, false);
        if (chance24(rng_, 0.5f)) tableLamp(s->frame.shifted(w * 0.3f, 0), 0.78f);
        vase(s->frame, -w * 0.25f, 0, 0.78f);
        pictureAbove(*s, 1.3f, w);
      }
    }
    if (minSide() >= 1.3f && chance24(rng_, 0.4f)) {
      if (auto s = placeSimple(0.5f, 0.18f, 0.5f, Mount::Low)) bench(s->frame, 0.5f, 0.18f, 0.45f);
    }
    if (chance24(rng_, 0.4f)) coatHooks();
    if (chance24(rng_, 0.5f)) {
      const float r = 0.18f;
      if (auto s = placeSimple(r, r, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.02f)) plant(s->frame, 0, uniform24(rng_, 0.6f, 1.1f), r);
    }
    const int pics = std::max(1, int(maxSide() / 2.0f));
    for (int k = 0; k < pics; ++k) picture();
    ceilingLamps(std::max(1, int(maxSide() / 2.5f)));
  }

  void office() {
    deskCorner();
    for (int k = 0, n = uniformInt(rng_, 1, 2); k < n; ++k) {
      const float w = uniform24(rng_, 0.8f, 1.2f), h = std::min(uniform24(rng_, 1.8f, 2.1f), H() - 0.1f);
      if (auto s = placeSimple(w * 0.5f, 0.18f, h, Mount::Tall)) bookcase(s->frame, w * 0.5f, 0.18f, h, wood_);
    }
    if (chance24(rng_, 0.7f)) {
      if (auto s = placeSimple(0.22f, 0.3f, 0.75f, Mount::Low, WallSpec::Corner)) chest(s->frame, 0.22f, 0.3f, 0.72f, 3, 1, st_.metal, "cabinet");
    }
    if (chance24(rng_, 0.4f)) {
      if (auto s = placeSimple(0.42f, 0.42f, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.05f)) armchair(s->frame, 0.42f, 0.42f, fabric());
    }
    floorPlant();
    picture();
    if (chance24(rng_, 0.5f)) wallClock();
    ceilingLamps(1);
    if (chance24(rng_, 0.6f)) curtains();
  }

  void closet() {
    const float h = std::min(2.1f, H() - 0.05f);
    for (int k = 0; k < 2; ++k) {
      float w = std::min(uniform24(rng_, 0.9f, 1.8f), maxSide() - 0.1f);
      for (; w >= 0.6f; w -= 0.3f) {
        if (auto s = placeSimple(w * 0.5f, 0.28f, h, Mount::Tall, WallSpec::Corner, 0, 0.01f)) {
          closetUnit(*s, w * 0.5f, 0.28f, h);
          break;
        }
      }
    }
    if (chance24(rng_, 0.6f)) {
      if (auto s = placeSimple(0.4f, 0.22f, 0.9f, Mount::Low)) chest(s->frame, 0.4f, 0.22f, 0.85f, 3, 1, wood_);
    }
    if (chance24(rng_, 0.5f)) {
      if (auto s = placeSimple(0.2f, 0.2f, 0.5f, Mount::Low, WallSpec::Corner)) basket(s->frame, 0, 0, 0, 0.18f, 0.45f);
    }
    ceilingLamps(1);
  }

  void laundry() {
    // Washer and dryer side by side, a shelf above.
    WallSpec s;
    s.hx = 0.6f;
    s.hy = 0.31f;
    s.z1 = 0.9f;
    s.gap = 0.02f;
    s.mount = Mount::Low;
    s.pref = WallSpec::Corner;
    if (auto slot = place(s)) {
      washer(slot->frame.shifted(-0.3f, 0), 0.295f, 0.31f, 0.85f);
      washer(slot->frame.shifted(0.3f, 0), 0.295f, 0.31f, 0.85f);
      if (H() >= 2.2f) {
        const Frame sf = planner_.wallFrame(slot->wall, slot->t, 0.14f, 0.005f);
        const Rect foot = sf.foot(0, 0, 0.6f, 0.14f);
        if (planner_.fits(foot, 1.35f, 1.75f, Mount::Wall)) {
          planner_.occupy(foot, 1.35f, 1.75f, Mount::Wall);
          {
            auto o = obj("shelving", sf);
            o.box(0, 0, 1.4f, 0.6f, 0.14f, 0.025f, wood_);
            for (float sx : {-1.0f, 1.0f}) o.box(sx * 0.5f, -0.1f, 1.3f, 0.01f, 0.03f, 0.1f, st_.metal);
          }
          auto o = obj("objects", sf);
          for (int k = 0; k < 4; ++k) {
            o.box(-0.45f + 0.22f * float(k), 0, 1.425f, 0.05f, 0.07f, uniform24(rng_, 0.15f, 0.28f), accent());
          }
        }
      }
    }
    {
      const float w = 0.6f;
      if (auto s2 = placeSimple(w * 0.5f, 0.25f, 1.05f, Mount::Low, WallSpec::Any, 0, 0.01f)) vanity(*s2, w * 0.5f, 0.25f);
    }
    if (auto s3 = placeSimple(0.2f, 0.2f, 0.5f, Mount::Low, WallSpec::Corner)) basket(s3->frame, 0, 0, 0, 0.19f, 0.45f);
    if (chance24(rng_, 0.7f)) {
      const float h = std::min(1.8f, H() - 0.1f);
      if (auto s4 = placeSimple(0.4f, 0.2f, h, Mount::Tall)) {
        bookcaseShelvesWithTowels(*s4, 0.4f, 0.2f, h);
      }
    }
    ceilingLamps(1);
  }

  void entryway() {
    if (chance24(rng_, 0.6f)) {
      const float w = uniform24(rng_, 0.8f, 1.2f);
      if (auto s = placeSimple(w * 0.5f, 0.18f, 1.0f, Mount::Low)) {
        cabinet(s->frame, w * 0.5f, 0.18f, 0.9f, 2, st_.paintedWood);
        mirrorAbove(*s, 1.2f, std::min(w, 0.7f), 0.7f);
        if (chance24(rng_, 0.5f)) vase(s->frame, w * 0.3f, 0, 0.9f);
      }
    } else {
      if (auto s = placeSimple(0.55f, 0.2f, 0.5f, Mount::Low)) bench(s->frame, 0.55f, 0.2f, 0.45f);
      mirrorOnWall(1.1f, 0.5f, 0.8f);
    }
    coatHooks();
    if (chance24(rng_, 0.6f)) {
      if (auto s = placeSimple(0.13f, 0.13f, 0.9f, Mount::Low, WallSpec::Corner)) {
        auto o = obj("objects", s->frame);  // umbrella stand
        o.cyl(0, 0, 0, 0.12f, 0.5f, 24, st_.metal);
        o.tube(v3(0.03f, 0.02f, 0.1f), v3(0.05f, 0.0f, 0.85f), 0.012f, 8, accent());
      }
    }
    floorPlant();
    if (chance24(rng_, 0.5f)) picture();
    ceilingLamps(1);
  }

  void generic() {
    if (chance24(rng_, 0.6f)) {
      const float w = uniform24(rng_, 0.6f, 1.2f);
      if (auto s = placeSimple(w * 0.5f, 0.22f, 0.9f, Mount::Low)) cabinet(s->frame, w * 0.5f, 0.22f, 0.85f, 2, wood_);
    }
    if (chance24(rng_, 0.5f)) {
      if (auto s = placeSimple(0.25f, 0.25f, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.05f)) chair(s->frame, wood_, true);
    }
    floorPlant();
    picture();
    ceilingLamps(1);
  }

  const RoomSpace& room_;
  const HouseStyle& st_;
  std::mt19937_64& rng_;
  MeshBuilder& mb_;
  std::vector<SceneObject>& objects_;
  FurniturePlanner planner_;
  int wood_ = 0, otherWood_ = 0, fabric_ = 0, accent_ = 0;
};

}  // namespace

void furnishRoom(const RoomSpace& room, const HouseStyle& style, std::mt19937_64& rng, MeshBuilder& mb,
                 std::vector<SceneObject>& objects) {
  const Rect& in = room.interior;
  if (!(in.x1 > in.x0 + 0.3f && in.y1 > in.y0 + 0.3f) || room.ceilingZ - room.floorZ < 1.5f) return;
  Furnisher(room, style, rng, mb, objects).run();
}

}  // namespace justask::scene
