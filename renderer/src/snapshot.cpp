#include "justask/renderer/snapshot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "justask/core/error.h"
#include "justask/scene/mesh_builder.h"

namespace justask::renderer {

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapPi(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

cv::Scalar bgr(const std::array<uint8_t, 3>& c) { return cv::Scalar(c[2], c[1], c[0]); }

/// Text with a dark outline, so it reads on any background (anchor = baseline left).
void outlinedText(cv::Mat& img, const std::string& text, cv::Point org, double scale, const cv::Scalar& color,
                  int thickness) {
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), thickness + 2, cv::LINE_AA);
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, color, thickness, cv::LINE_AA);
}

std::string relativeText(double relHeading) {
  const int deg = int(std::lround(std::abs(relHeading) * 180.0 / kPi));
  if (deg == 0) return "ahead";
  return std::to_string(deg) + " deg " + (relHeading > 0 ? "right" : "left");
}

}  // namespace

std::array<uint8_t, 3> snapshotMarkerColor(int label) {
  static const std::array<uint8_t, 3> kPalette[8] = {
      {255, 0, 255}, {0, 255, 255}, {255, 255, 0}, {255, 96, 0},
      {0, 255, 64},  {64, 96, 255}, {255, 0, 96},  {160, 255, 0},
  };
  const int i = ((label - 1) % 8 + 8) % 8;
  return kPalette[i];
}

ImageRGB makeSnapshot(Renderer& renderer, std::shared_ptr<const scene::Scene> scene, const CameraPose& pose,
                      const RenderSettings& settings, const std::vector<SnapshotCandidate>& candidates,
                      const SnapshotOptions& options, SnapshotLayout* layout) {
  if (!scene) throw InvalidArgument("makeSnapshot: no scene");
  settings.validate();
  if (!(options.markerHeight > 0 && options.markerRadius > 0 && options.headSize > 0)) {
    throw InvalidArgument("snapshot marker sizes must be positive");
  }

  // 1. The scene with one pole + head per candidate, each with its own instance id.
  auto marked = std::make_shared<scene::Scene>(*scene);
  const size_t oldVerts = marked->positions.size();
  if (marked->uvs.empty()) marked->uvs.assign(oldVerts, scene::Vec2f::Zero());
  if (marked->normals.size() != oldVerts) marked->normals.clear();
  {
    scene::MeshBuilder mb(*marked);
    for (size_t i = 0; i < candidates.size(); ++i) {
      const SnapshotCandidate& c = candidates[i];
      const auto col = snapshotMarkerColor(c.label);
      scene::Material m;
      m.name = "snapshot_marker_" + std::to_string(c.label);
      m.diffuse = {col[0] / 255.0f, col[1] / 255.0f, col[2] / 255.0f};
      const int mat = mb.addMaterial(m);
      const scene::SemanticIds sem{0, kSnapshotMarkerInstance + int(i), -1};
      const float h = float(options.markerHeight), hs = float(options.headSize);
      mb.addCylinder(float(c.x), float(c.y), float(c.z), float(options.markerRadius), h, 12, mat, sem);
      mb.addBox(float(c.x), float(c.y), float(c.z) + h, hs / 2, hs / 2, hs, 0.0f, mat, sem);
    }
  }
  if (!marked->colors.empty()) marked->colors.resize(marked->positions.size(), scene::Vec3f{1, 1, 1});
  if (!marked->normals.empty() && marked->normals.size() != marked->positions.size()) marked->normals.clear();
  marked->finalize();
  renderer.setScene(marked);

  // 2. The view, with labels to know which heads are visible.
  RenderSettings s = settings;
  s.rgb = true;
  s.semantic = true;
  Frame frame = renderer.render(pose, s);
  const int w = s.width, h = s.height;

  // 3. Panel layout.
  const double scale = options.fontScale > 0 ? options.fontScale : std::max(0.4, h / 900.0);
  const int thick = std::max(1, int(std::lround(scale * 1.6)));
  const int lineH = int(std::lround(30 * scale)) + 6;
  const int compassH = options.compass ? std::max(28, int(std::lround(48 * scale))) : 0;
  // Legend entries: "k: <relative heading>, <distance>", as wide as the widest one.
  std::vector<std::string> entries;
  int entryW = 1;
  for (const auto& c : candidates) {
    const double dx = c.x - pose.position.x(), dy = c.y - pose.position.y();
    char dist[32];
    std::snprintf(dist, sizeof(dist), "%.1f m", std::sqrt(dx * dx + dy * dy));
    entries.push_back(std::to_string(c.label) + ": " + relativeText(wrapPi(std::atan2(dx, dy) - pose.heading)) + ", " +
                      dist);
    int base = 0;
    const cv::Size ts = cv::getTextSize(entries.back(), cv::FONT_HERSHEY_SIMPLEX, scale * 0.8, 1, &base);
    entryW = std::max(entryW, ts.width + lineH + 16);
  }
  const int perRow = std::max(1, w / std::max(1, entryW));
  const int legendRows = options.legend ? std::max(1, int((candidates.size() + size_t(perRow) - 1) / size_t(perRow))) : 0;
  const int legendH = options.legend ? legendRows * lineH + 8 : 0;
  const int totalH = h + compassH + legendH;

  cv::Mat canvas(totalH, w, CV_8UC3, cv::Scalar(32, 32, 32));
  {
    cv::Mat rgb(h, w, CV_8UC3, frame.rgb.data.data());
    cv::Mat view;
    cv::cvtColor(rgb, view, cv::COLOR_RGB2BGR);
    view.copyTo(canvas(cv::Rect(0, 0, w, h)));
  }

  // 4. Numbers at the visible heads.
  const CameraBasis basis = cameraBasis(pose.heading, pose.elevation);
  const double tanV = std::tan(s.vfov / 2.0), tanH = tanV * double(w) / double(h);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const SnapshotCandidate& c = candidates[i];
    const double head[3] = {c.x - pose.position.x(), c.y - pose.position.y(), c.z + options.markerHeight + options.headSize / 2 - pose.position.z()};
    const double zc = head[0] * basis.forward[0] + head[1] * basis.forward[1] + head[2] * basis.forward[2];
    if (zc <= s.nearPlane || zc >= s.farPlane) continue;
    const double xr = head[0] * basis.right[0] + head[1] * basis.right[1] + head[2] * basis.right[2];
    const double yu = head[0] * basis.up[0] + head[1] * basis.up[1] + head[2] * basis.up[2];
    const double px = (xr / zc / tanH + 1.0) * w / 2.0, py = (1.0 - yu / zc / tanV) * h / 2.0;
    // Search the head's projected square for the marker's own instance id.
    const double halfPx = std::max(2.0, options.headSize * 0.75 / zc / tanV * h / 2.0);
    const int x0 = std::max(0, int(std::floor(px - halfPx))), x1 = std::min(w - 1, int(std::ceil(px + halfPx)));
    const int y0 = std::max(0, int(std::floor(py - halfPx))), y1 = std::min(h - 1, int(std::ceil(py + halfPx)));
    const int id = kSnapshotMarkerInstance + int(i);
    int hits = 0;
    double sx = 0, sy = 0;
    for (int yy = y0; yy <= y1; ++yy) {
      for (int xx = x0; xx <= x1; ++xx) {
        if (frame.labels.instance[size_t(yy) * size_t(w) + size_t(xx)] == id) {
          ++hits;
          sx += xx;
          sy += yy;
        }
      }
    }
    if (hits == 0) continue;
    const std::string text = std::to_string(c.label);
    int base = 0;
    const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale * 1.2, thick + 1, &base);
    const int cx = int(std::lround(sx / hits)), cy = int(std::lround(sy / hits)) - int(halfPx) - 4;
    const cv::Point org(cx - ts.width / 2, std::max(ts.height + 2, cy));
    outlinedText(canvas, text, org, scale * 1.2, cv::Scalar(255, 255, 255), thick + 1);
  }

  // 5. Compass: 360 degrees across the width, the agent's heading in the middle.
  SnapshotLayout lay;
  lay.viewHeight = h;
  if (options.compass) {
    const int top = h;
    lay.compassTop = top;
    cv::rectangle(canvas, cv::Rect(0, top, w, compassH), cv::Scalar(20, 20, 20), cv::FILLED);
    auto xOf = [&](double rel) { return int(std::lround((wrapPi(rel) / (2 * kPi) + 0.5) * w)); };
    const double hfov = 2.0 * std::atan(tanH);
    cv::rectangle(canvas, cv::Point(xOf(-hfov / 2), top), cv::Point(xOf(hfov / 2), top + compassH - 1),
                  cv::Scalar(70, 70, 70), cv::FILLED);
    for (int deg = 0; deg < 360; deg += 30) {
      const double rel = deg * kPi / 180.0 - pose.heading;
      const int x = xOf(rel);
      const bool major = deg % 90 == 0;
      cv::line(canvas, cv::Point(x, top), cv::Point(x, top + (major ? compassH / 2 : compassH / 4)),
               cv::Scalar(200, 200, 200), 1);
      if (major) {
        outlinedText(canvas, std::to_string(deg), cv::Point(x + 3, top + compassH - 4), scale * 0.7,
                     cv::Scalar(200, 200, 200), 1);
      }
    }
    const int mid = w / 2;
    const std::vector<cv::Point> tri = {{mid - 7, top}, {mid + 7, top}, {mid, top + 10}};
    cv::fillConvexPoly(canvas, tri, cv::Scalar(255, 255, 255), cv::LINE_AA);
    for (const auto& c : candidates) {
      const double rel = std::atan2(c.x - pose.position.x(), c.y - pose.position.y()) - pose.heading;
      const int x = xOf(rel);
      const int y = top + compassH / 2 + 2;
      cv::circle(canvas, cv::Point(x, y), std::max(4, compassH / 5), bgr(snapshotMarkerColor(c.label)), cv::FILLED,
                 cv::LINE_AA);
      outlinedText(canvas, std::to_string(c.label), cv::Point(x + compassH / 5 + 2, y + 5), scale * 0.7,
                   cv::Scalar(255, 255, 255), 1);
    }
  }

  // 6. Legend: number, relative heading, horizontal distance.
  if (options.legend) {
    const int top = h + compassH;
    lay.legendTop = top;
    if (candidates.empty()) {
      outlinedText(canvas, "no navigable candidates", cv::Point(6, top + lineH - 6), scale * 0.8,
                   cv::Scalar(220, 220, 220), 1);
    }
    for (size_t i = 0; i < candidates.size(); ++i) {
      const SnapshotCandidate& c = candidates[i];
      const int row = int(i) / perRow, col = int(i) % perRow;
      const int x = 6 + col * entryW, y = top + 4 + row * lineH;
      const int box = lineH - 10;
      cv::rectangle(canvas, cv::Rect(x, y + 2, box, box), bgr(snapshotMarkerColor(c.label)), cv::FILLED);
      outlinedText(canvas, entries[i], cv::Point(x + box + 6, y + lineH - 10), scale * 0.8, cv::Scalar(230, 230, 230),
                   1);
    }
  }
  if (layout) *layout = lay;

  ImageRGB out;
  out.width = w;
  out.height = totalH;
  out.data.resize(size_t(w) * size_t(totalH) * 3);
  cv::Mat dst(totalH, w, CV_8UC3, out.data.data());
  cv::cvtColor(canvas, dst, cv::COLOR_BGR2RGB);
  return out;
}

}  // namespace justask::renderer
