#include "justask/bench/render_bench.h"
#include "justask/bench/xorshift.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "justask/core/error.h"
#include "justask/core/timer.h"
#include "justask/renderer/panorama.h"
#include "justask/scene/procedural_house.h"

namespace justask::bench {

using namespace justask::renderer;
using scene::Scene;
using scene::Vec2f;
using scene::Vec3f;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kStressTriangles = 1000000;

volatile size_t gSink = 0;


Vec3f mid(const Vec3f& a, const Vec3f& b) { return {0.5f * (a.x() + b.x()), 0.5f * (a.y() + b.y()), 0.5f * (a.z() + b.z())}; }
Vec2f mid(const Vec2f& a, const Vec2f& b) { return {0.5f * (a.x() + b.x()), 0.5f * (a.y() + b.y())}; }

// One level of midpoint subdivision: every triangle becomes four, edge midpoints shared.
Scene subdivideOnce(const Scene& s) {
  Scene out;
  out.name = s.name;
  out.source = s.source;
  out.positions = s.positions;
  out.normals = s.normals;
  out.uvs = s.uvs;
  out.colors = s.colors;
  out.materials = s.materials;
  out.textures = s.textures;
  out.levels = s.levels;
  out.rooms = s.rooms;
  out.objects = s.objects;
  const size_t nt = s.triangleCount();
  out.indices.reserve(nt * 12);
  out.triangleMaterial.reserve(nt * 4);
  out.triangleSemantics.reserve(nt * 4);
  std::unordered_map<uint64_t, uint32_t> midpoints;
  midpoints.reserve(nt * 2);
  auto midpoint = [&](uint32_t a, uint32_t b) {
    const uint64_t key = (uint64_t(std::min(a, b)) << 32) | uint64_t(std::max(a, b));
    auto it = midpoints.find(key);
    if (it != midpoints.end()) return it->second;
    const auto idx = uint32_t(out.positions.size());
    out.positions.push_back(mid(out.positions[a], out.positions[b]));
    // Normals stay linear (not renormalised), so the interpolated field is the original one.
    if (!out.normals.empty()) out.normals.push_back(mid(out.normals[a], out.normals[b]));
    if (!out.uvs.empty()) out.uvs.push_back(mid(out.uvs[a], out.uvs[b]));
    if (!out.colors.empty()) out.colors.push_back(mid(out.colors[a], out.colors[b]));
    midpoints.emplace(key, idx);
    return idx;
  };
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t a = s.indices[3 * t], b = s.indices[3 * t + 1], c = s.indices[3 * t + 2];
    const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    const uint32_t tris[4][3] = {{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}};
    for (const auto& tri : tris) {
      out.indices.insert(out.indices.end(), tri, tri + 3);
      out.triangleMaterial.push_back(s.triangleMaterial[t]);
      out.triangleSemantics.push_back(s.triangleSemantics[t]);
    }
  }
  return out;
}

RenderSettings settingsFor(int width, int height) {
  RenderSettings s;
  s.width = width;
  s.height = height;
  s.vfov = kPi / 3.0;
  s.rgb = true;
  s.shading = Shading::Lit;
  return s;
}

// Views/s of single render() calls over `poses`, at least one call.
double singleViewRate(Renderer& r, const std::vector<CameraPose>& poses, const RenderSettings& s,
                      double seconds) {
  gSink = gSink + r.render(poses[0], s).rgb.data[0];  // warm-up
  size_t views = 0;
  Stopwatch clock;
  do {
    const Frame f = r.render(poses[views % poses.size()], s);
    gSink = gSink + f.rgb.data[f.rgb.data.size() / 2];
    ++views;
  } while (clock.seconds() < seconds);
  return double(views) / clock.seconds();
}

// Views/s of 36-view panoramas through renderMany(), at least one panorama.
double panoramaRate(Renderer& r, const std::vector<CameraPose>& centres, const RenderSettings& s,
                    double seconds) {
  gSink = gSink + r.renderMany(discretizedViewPoses(centres[0].position), s).size();
  size_t views = 0, k = 0;
  Stopwatch clock;
  do {
    const CameraPose& c = centres[k++ % centres.size()];
    const std::vector<Frame> frames = r.renderMany(discretizedViewPoses(c.position), s);
    gSink = gSink + frames.back().rgb.data[0];
    views += frames.size();
  } while (clock.seconds() < seconds);
  return double(views) / clock.seconds();
}

std::string tris(size_t n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2fM triangles", double(n) / 1e6);
  return buf;
}

}  // namespace

std::shared_ptr<const Scene> subdividedScene(const Scene& base, size_t minTriangles) {
  Scene s = base;
  while (s.triangleCount() > 0 && s.triangleCount() < minTriangles) s = subdivideOnce(s);
  s.name = base.name + "_subdivided";
  s.finalize();
  return std::make_shared<const Scene>(std::move(s));
}

std::vector<CameraPose> roomPoses(const Scene& house, size_t count, uint64_t seed) {
  std::vector<const scene::Room*> rooms;
  for (const auto& r : house.rooms) {
    if (!r.box.empty() && r.box.max.x() - r.box.min.x() > 1.0f && r.box.max.y() - r.box.min.y() > 1.0f && r.code != 's') {
      rooms.push_back(&r);
    }
  }
  if (rooms.empty()) throw InvalidArgument("roomPoses: scene '" + house.name + "' has no rooms of at least 1x1 m");
  XorShift rng{seed * 0x9E3779B97F4A7C15ull + 12345};
  std::vector<CameraPose> out;
  for (size_t i = 0; i < count; ++i) {
    const scene::Room& r = *rooms[rng.next() % rooms.size()];
    CameraPose p;
    p.position.x() = r.box.min.x() + 0.4 + rng.uniform() * (r.box.max.x() - r.box.min.x() - 0.8);
    p.position.y() = r.box.min.y() + 0.4 + rng.uniform() * (r.box.max.y() - r.box.min.y() - 0.8);
    p.position.z() = r.box.min.z() + 1.5;
    p.heading = rng.uniform() * 2 * kPi;
    p.elevation = 0;
    out.push_back(p);
  }
  return out;
}

BenchReport runRenderBench(const RenderBenchOptions& o) {
  if (!(o.seconds > 0)) throw InvalidArgument("render bench: seconds must be positive");
  BenchReport report("render");
  scene::HouseOptions ho;
  ho.seed = o.seed;
  Stopwatch gen;
  const std::shared_ptr<const Scene> house = scene::generateHouse(ho);
  const double genT = gen.seconds();
  Stopwatch sub;
  const std::shared_ptr<const Scene> stress = subdividedScene(*house, kStressTriangles);
  const double subT = sub.seconds();
  report.setting("house", house->name + " (generateHouse seed " + std::to_string(o.seed) + ", " +
                              tris(house->triangleCount()) + ", " + std::to_string(house->textures.size()) +
                              " textures)");
  report.setting("stress", stress->name + " (the house, midpoint subdivision into 4 until >= 1M: " +
                               tris(stress->triangleCount()) + ", " + std::to_string(stress->positions.size()) +
                               " vertices; same image)");
  report.setting("views", "RGB only, Lit, vfov 60 deg; single = one render() per random pose 1.5 m above a "
                          "room floor; panorama = renderMany() of the 36 views of a viewpoint");
  report.setting("seconds", std::to_string(o.seconds));
  report.add("generate house", genT * 1000, "ms", "generateHouse");
  report.add("build stress scene", subT * 1000, "ms", "subdivision + finalize");

  const std::vector<CameraPose> poses = roomPoses(*house, 64, o.seed);
  struct Size {
    int w, h;
  };
  const Size sizes[2] = {{224, 224}, {640, 480}};
  struct Scn {
    const char* name;
    std::shared_ptr<const Scene> scene;
  };
  const Scn scenes[2] = {{"house", house}, {"stress", stress}};
  // rates[backend][scene][size][mode]
  std::vector<std::array<double, 8>> rates(o.backends.size());
  std::vector<bool> measured(o.backends.size(), false);
  for (size_t b = 0; b < o.backends.size(); ++b) {
    rates[b].fill(0);
    const std::string bn = backendName(o.backends[b]);
    std::unique_ptr<Renderer> r;
    try {
      BackendRequest req;
      req.backend = o.backends[b];
      req.threads = o.threads;
      r = createRenderer(req);
    } catch (const std::exception& e) {
      report.setting(bn, std::string("unavailable: ") + e.what());
      continue;
    }
    if (r->backend() != o.backends[b]) {
      report.setting(bn, "unavailable: fell back to " + r->description());
      continue;
    }
    report.setting(bn, r->description());
    measured[b] = true;
    for (int si = 0; si < 2; ++si) {
      Stopwatch up;
      r->setScene(scenes[si].scene);
      report.add(bn + " " + scenes[si].name + " setScene", up.seconds() * 1000, "ms",
                 "BVH build / upload, " + tris(scenes[si].scene->triangleCount()));
      for (int zi = 0; zi < 2; ++zi) {
        const RenderSettings s = settingsFor(sizes[zi].w, sizes[zi].h);
        const std::string res = std::to_string(sizes[zi].w) + "x" + std::to_string(sizes[zi].h);
        const double single = singleViewRate(*r, poses, s, o.seconds);
        const double pano = panoramaRate(*r, poses, s, o.seconds);
        rates[b][size_t(si * 4 + zi * 2)] = single;
        rates[b][size_t(si * 4 + zi * 2 + 1)] = pano;
        report.add(bn + " " + scenes[si].name + " " + res + " single", single, "views/s", "one render() per view");
        report.add(bn + " " + scenes[si].name + " " + res + " panorama", pano, "views/s",
                   "36 views per renderMany()");
      }
    }
  }
  // Ratios Embree / OSMesa (the floor: >= 3 on the 1M-triangle scene).
  size_t ie = o.backends.size(), io = o.backends.size();
  for (size_t b = 0; b < o.backends.size(); ++b) {
    if (!measured[b]) continue;
    if (o.backends[b] == Backend::Embree) ie = b;
    if (o.backends[b] == Backend::OSMesa) io = b;
  }
  if (ie < o.backends.size() && io < o.backends.size()) {
    const char* modes[2] = {"single", "panorama"};
    for (int si = 0; si < 2; ++si) {
      for (int zi = 0; zi < 2; ++zi) {
        for (int m = 0; m < 2; ++m) {
          const size_t k = size_t(si * 4 + zi * 2 + m);
          if (rates[io][k] <= 0) continue;
          report.add(std::string("embree/osmesa ") + scenes[si].name + " " + std::to_string(sizes[zi].w) + "x" +
                         std::to_string(sizes[zi].h) + " " + modes[m],
                     rates[ie][k] / rates[io][k], "x", "ratio of views/s");
        }
      }
    }
  }
  return report;
}

}  // namespace justask::bench
