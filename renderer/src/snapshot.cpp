#include "justask/renderer/snapshot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "justask/core/error.h"
#include "justask/renderer/panorama.h"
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

SnapshotKind parseSnapshotKind(const std::string& name) {
  if (name == "panorama") return SnapshotKind::Panorama;
  if (name == "view") return SnapshotKind::View;
  throw InvalidArgument("snapshot kind must be panorama or view, got '" + name + "'");
}

std::string snapshotKindName(SnapshotKind kind) { return kind == SnapshotKind::View ? "view" : "panorama"; }

namespace {

// The camera centre of a pose (the one place that reads CameraPose's coordinates).
Eigen::Vector3d centreOf(const CameraPose& pose) { return pose.position; }

// A unit world direction for a heading and an elevation, as the panorama functions take it.
Eigen::Vector3d directionOf(double heading, double elevation) {
  return {std::sin(heading) * std::cos(elevation), std::cos(heading) * std::cos(elevation), std::sin(elevation)};
}

// The centre of candidate c's marker head, world metres.
Eigen::Vector3d headOf(const SnapshotCandidate& c, const SnapshotOptions& o) {
  return c.position + Eigen::Vector3d(0, 0, o.markerHeight + o.headSize / 2);
}

// The scene with one pole + head per candidate, each with its own instance id.
std::shared_ptr<scene::Scene> markedScene(const scene::Scene& scene, const std::vector<SnapshotCandidate>& candidates,
                                          const SnapshotOptions& options) {
  auto marked = std::make_shared<scene::Scene>(scene);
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
      const float x = float(c.position.x()), y = float(c.position.y()), z = float(c.position.z());
      mb.addCylinder(x, y, z, float(options.markerRadius), h, 12, mat, sem);
      mb.addBox(x, y, z + h, hs / 2, hs / 2, hs, 0.0f, mat, sem);
    }
  }
  if (!marked->colors.empty()) marked->colors.resize(marked->positions.size(), scene::Vec3f{1, 1, 1});
  if (!marked->normals.empty() && marked->normals.size() != marked->positions.size()) marked->normals.clear();
  marked->finalize();
  return marked;
}

double fontScaleOf(const SnapshotOptions& options, int height) {
  return options.fontScale > 0 ? options.fontScale : std::max(0.4, height / 900.0);
}

// The View snapshot (BGR canvas) of the marked scene already set in `renderer`.
cv::Mat renderViewPanel(Renderer& renderer, const CameraPose& pose, const RenderSettings& settings,
                        const std::vector<SnapshotCandidate>& candidates, const SnapshotOptions& options,
                        SnapshotLayout& lay) {
  const Eigen::Vector3d centre = centreOf(pose);
  // 1. The view, with labels to know which heads are visible.
  RenderSettings s = settings;
  s.rgb = true;
  s.semantic = true;
  Frame frame = renderer.render(pose, s);
  const int w = s.width, h = s.height;

  // 2. Panel layout.
  const double scale = fontScaleOf(options, h);
  const int thick = std::max(1, int(std::lround(scale * 1.6)));
  const int lineH = int(std::lround(30 * scale)) + 6;
  const int compassH = options.compass ? std::max(28, int(std::lround(48 * scale))) : 0;
  // Legend entries: "k: <relative heading>, <distance>", as wide as the widest one.
  std::vector<std::string> entries;
  int entryW = 1;
  for (const auto& c : candidates) {
    const Eigen::Vector3d d = c.position - centre;
    char dist[32];
    std::snprintf(dist, sizeof(dist), "%.1f m", std::hypot(d.x(), d.y()));
    entries.push_back(std::to_string(c.label) + ": " + relativeText(wrapPi(std::atan2(d.x(), d.y()) - pose.heading)) +
                      ", " + dist);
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

  // 3. Numbers at the visible heads.
  const CameraBasis basis = cameraBasis(pose.heading, pose.elevation);
  const Eigen::Vector3d &fwd = basis.forward, &right = basis.right, &up = basis.up;
  const double tanV = std::tan(s.vfov / 2.0), tanH = tanV * double(w) / double(h);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const SnapshotCandidate& c = candidates[i];
    const Eigen::Vector3d head = headOf(c, options) - centre;
    const double zc = head.dot(fwd);
    if (zc <= s.nearPlane || zc >= s.farPlane) continue;
    const double px = (head.dot(right) / zc / tanH + 1.0) * w / 2.0, py = (1.0 - head.dot(up) / zc / tanV) * h / 2.0;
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
    lay.viewMarkers.push_back({c.label, double(cx), double(org.y - ts.height / 2), 0.0, true});
  }

  // 4. Compass: 360 degrees across the width, the agent's heading in the middle.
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
      const Eigen::Vector3d d = c.position - centre;
      const int x = xOf(std::atan2(d.x(), d.y()) - pose.heading);
      const int y = top + compassH / 2 + 2;
      cv::circle(canvas, cv::Point(x, y), std::max(4, compassH / 5), bgr(snapshotMarkerColor(c.label)), cv::FILLED,
                 cv::LINE_AA);
      outlinedText(canvas, std::to_string(c.label), cv::Point(x + compassH / 5 + 2, y + 5), scale * 0.7,
                   cv::Scalar(255, 255, 255), 1);
    }
  }

  // 5. Legend: number, relative heading, horizontal distance.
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
  return canvas;
}

// The panoramic strip (BGR) of the marked scene already set in `renderer`, with a badge per
// candidate (lay.markers, strip coordinates).
cv::Mat renderStrip(Renderer& renderer, const CameraPose& pose, const RenderSettings& settings,
                    const std::vector<SnapshotCandidate>& candidates, const SnapshotOptions& options,
                    SnapshotLayout& lay) {
  const Eigen::Vector3d centre = centreOf(pose);
  const int W = options.stripWidth > 0 ? options.stripWidth : 2 * settings.width;
  const double band = options.stripTop - options.stripBottom;
  const int H = std::max(8, int(std::lround(W * band / (2 * kPi))));
  // A cube map of about the strip's resolution (90 degrees per face side).
  RenderSettings cs = settings;
  cs.rgb = true;
  cs.semantic = true;
  cs.depth = false;
  const CubeMap cube = renderCubeMap(renderer, centre, std::max(16, W / 4), cs);
  auto headingAt = [&](double x) { return pose.heading + 2 * kPi * (x + 0.5) / W - kPi; };
  auto elevationAt = [&](double y) { return options.stripTop - band * (y + 0.5) / H; };
  cv::Mat strip(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y) {
    const double e = elevationAt(y);
    auto* row = strip.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x) {
      const auto c = sampleCubeRgb(cube, directionOf(headingAt(x), e));
      row[x] = cv::Vec3b(uint8_t(std::lround(c.z())), uint8_t(std::lround(c.y())), uint8_t(std::lround(c.x())));
    }
  }
  // The current view's horizontal extent and the directions around.
  const double scale = fontScaleOf(options, settings.height);
  const double tanV = std::tan(settings.vfov / 2.0);
  const double halfH = std::atan(tanV * double(settings.width) / double(settings.height));
  const int vx0 = int(std::lround((kPi - halfH) / (2 * kPi) * W)), vx1 = int(std::lround((kPi + halfH) / (2 * kPi) * W));
  cv::rectangle(strip, cv::Point(vx0, 0), cv::Point(vx1, H - 1), cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  const std::pair<double, const char*> marks[] = {{0.0, "behind"}, {0.25, "left"}, {0.5, "ahead"}, {0.75, "right"}};
  for (const auto& [f, text] : marks) {
    const int x = int(std::lround(f * W));
    cv::line(strip, cv::Point(x, 0), cv::Point(x, H / 12), cv::Scalar(230, 230, 230), 1);
    outlinedText(strip, text, cv::Point(std::min(x + 4, W - 60), int(std::lround(16 * scale)) + 4), scale * 0.6,
                 cv::Scalar(230, 230, 230), 1);
  }
  // 2. A badge per candidate at its head's direction, inside the strip.
  const double radius = std::clamp(H / 8.0, 9.0, 24.0);
  const int thick = std::max(1, int(std::lround(scale * 1.6)));
  for (size_t i = 0; i < candidates.size(); ++i) {
    const SnapshotCandidate& c = candidates[i];
    const Eigen::Vector3d d = headOf(c, options) - centre;
    const double rel = wrapPi(std::atan2(d.x(), d.y()) - pose.heading);
    const double elev = std::atan2(d.z(), std::hypot(d.x(), d.y()));
    // Visible where the head's own instance id is among the texels around its direction.
    const double ang = std::atan2(options.headSize / 2, std::max(d.norm(), 1e-6));
    const double heading = pose.heading + rel;
    bool visible = false;
    for (int dy = -1; dy <= 1 && !visible; ++dy) {
      for (int dx = -1; dx <= 1 && !visible; ++dx) {
        int face = 0;
        const size_t t = nearestCubeTexel(cube, directionOf(heading + dx * ang, elev + dy * ang), face);
        visible = cube.faces[size_t(face)].labels.instance[t] == kSnapshotMarkerInstance + int(i);
      }
    }
    const double px = std::clamp((rel + kPi) / (2 * kPi) * W, radius + 1, W - radius - 2);
    double py = std::clamp((options.stripTop - elev) / band * H - radius, radius + 1, H - radius - 2);
    // Candidates in about the same direction: the later badge moves up or down, off the others
    // (inside the strip), so that every number can be read and clicked.
    const double step = 2 * radius + 4;
    for (int k = 1; k <= 2 * int(H / step) + 2; ++k) {
      const bool clear = std::none_of(lay.markers.begin(), lay.markers.end(), [&](const SnapshotMarker& o) {
        return std::hypot(o.x - px, o.y - py) < 2 * radius + 2;
      });
      if (clear) break;
      const double base = std::clamp((options.stripTop - elev) / band * H - radius, radius + 1, H - radius - 2);
      const double tryY = base + (k % 2 == 1 ? -1 : 1) * step * ((k + 1) / 2);
      if (tryY >= radius + 1 && tryY <= H - radius - 2) py = tryY;
    }
    const cv::Point ctr(int(std::lround(px)), int(std::lround(py)));
    const cv::Scalar col = bgr(snapshotMarkerColor(c.label));
    cv::circle(strip, ctr, int(radius) + 2, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
    if (visible) {
      cv::circle(strip, ctr, int(radius), col, cv::FILLED, cv::LINE_AA);
    } else {
      cv::circle(strip, ctr, int(radius) - 2, col, std::max(4, int(radius / 3)), cv::LINE_AA);
    }
    const std::string text = std::to_string(c.label);
    int base = 0;
    const double ts = radius / 20.0;  // digits about as high as the radius
    const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, ts, thick, &base);
    outlinedText(strip, text, cv::Point(ctr.x - sz.width / 2, ctr.y + sz.height / 2), ts, cv::Scalar(255, 255, 255),
                 thick);
    lay.markers.push_back({c.label, px, py, radius, visible});
  }
  lay.stripWidth = W;
  lay.stripHeight = H;
  return strip;
}

}  // namespace

ImageRGB makeSnapshot(Renderer& renderer, std::shared_ptr<const scene::Scene> scene, const CameraPose& pose,
                      const RenderSettings& settings, const std::vector<SnapshotCandidate>& candidates,
                      const SnapshotOptions& options, SnapshotLayout* layout) {
  if (!scene) throw InvalidArgument("makeSnapshot: no scene");
  settings.validate();
  if (!(options.markerHeight > 0 && options.markerRadius > 0 && options.headSize > 0)) {
    throw InvalidArgument("snapshot marker sizes must be positive");
  }
  const bool pano = options.kind == SnapshotKind::Panorama;
  if (pano && !(options.stripTop > options.stripBottom && options.stripTop <= kPi / 2 && options.stripBottom >= -kPi / 2)) {
    throw InvalidArgument("snapshot strip elevations must satisfy -90 <= bottom < top <= 90 degrees");
  }
  if (pano && options.stripWidth < 0) throw InvalidArgument("snapshot strip width must be >= 0");
  renderer.setScene(markedScene(*scene, candidates, options));

  SnapshotLayout lay;
  cv::Mat view = renderViewPanel(renderer, pose, settings, candidates, options, lay);
  cv::Mat canvas = view;
  if (pano) {
    cv::Mat strip = renderStrip(renderer, pose, settings, candidates, options, lay);
    const int W = std::max(strip.cols, view.cols), gap = 6;
    canvas = cv::Mat(strip.rows + gap + view.rows, W, CV_8UC3, cv::Scalar(32, 32, 32));
    const int sx = (W - strip.cols) / 2, vx = (W - view.cols) / 2, vy = strip.rows + gap;
    strip.copyTo(canvas(cv::Rect(sx, 0, strip.cols, strip.rows)));
    view.copyTo(canvas(cv::Rect(vx, vy, view.cols, view.rows)));
    lay.stripTop = 0;
    lay.viewTop = vy;
    lay.viewLeft = vx;
    if (lay.compassTop >= 0) lay.compassTop += vy;
    if (lay.legendTop >= 0) lay.legendTop += vy;
    for (auto& m : lay.markers) m.x += sx;
    for (auto& m : lay.viewMarkers) m.x += vx, m.y += vy;
  }
  lay.width = canvas.cols;
  lay.height = canvas.rows;
  if (layout) *layout = lay;

  ImageRGB out;
  out.width = canvas.cols;
  out.height = canvas.rows;
  out.data.resize(size_t(out.width) * size_t(out.height) * 3);
  cv::Mat dst(out.height, out.width, CV_8UC3, out.data.data());
  cv::cvtColor(canvas, dst, cv::COLOR_BGR2RGB);
  return out;
}

}  // namespace justask::renderer
