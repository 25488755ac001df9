#pragma once
// The asking snapshot: the picture a person sees when the agent asks. World frame z-up,
// metres; headings clockwise from +y.
//
// Every navigable candidate is a numbered 3D marker standing on the floor (a pole with a cube
// on top, occluded by the scene through the renderer's depth test). Two kinds:
//   Panorama (the default): on top a panoramic strip, 360 degrees of heading around the camera
//     (an equirectangular band resampled from a cube map), the agent's heading in the middle
//     column (column x looks at relative heading 2 pi (x + 0.5) / W - pi, positive = right),
//     elevation from stripTop at the first row to stripBottom at the last (equal angles per
//     pixel in both directions). Every candidate gets a numbered badge at its marker head's
//     direction, always inside the strip: filled with its colour where the head is visible,
//     a ring where the scene hides it. Below the strip the View snapshot, centred.
//   View: the current view (settings' size and FOV) with the numbers drawn at the visible
//     heads, a compass strip (the agent's heading, the candidates' directions) and a legend
//     (number, relative heading, distance).

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "justask/renderer/renderer.h"

namespace justask::renderer {

/// A navigable candidate to mark: plain data from the caller (the renderer knows no graph;
/// train/question_snapshots.h makes these from a simulator state's navigable locations).
struct SnapshotCandidate {
  int label = 0;                                        ///< number drawn on the marker (e.g. the action index)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< floor point under the candidate, world metres
  std::string viewpointId;                              ///< for the legend / caller's bookkeeping
};

enum class SnapshotKind {
  Panorama,  ///< the panoramic strip with every candidate, above the view (the default)
  View,      ///< the current view with compass and legend only
};
/// "panorama" | "view"; InvalidArgument naming the value otherwise.
SnapshotKind parseSnapshotKind(const std::string& name);
std::string snapshotKindName(SnapshotKind kind);

/// How the snapshot looks.
struct SnapshotOptions {
  SnapshotKind kind = SnapshotKind::Panorama;
  double markerHeight = 1.0;   ///< pole height above the floor point, metres
  double markerRadius = 0.03;  ///< pole radius, metres
  double headSize = 0.16;      ///< side of the cube on top of the pole, metres
  bool compass = true;         ///< compass strip below the view
  bool legend = true;          ///< legend lines below the view (or the compass)
  double fontScale = 0.0;      ///< cv::putText scale, 0 = from the image height
  int stripWidth = 0;          ///< panoramic strip width, pixels; 0 = 2 x settings.width
  double stripTop = 0.4363323129985824;      ///< elevation of the strip's top edge, radians (25 deg)
  double stripBottom = -0.8726646259971648;  ///< elevation of its bottom edge, radians (-50 deg)
};

/// Marker colour of candidate `label` (RGB 0..255, saturated, distinct for labels 1..8).
std::array<uint8_t, 3> snapshotMarkerColor(int label);
/// Instance id the marker triangles of candidate number `i` (0-based) carry in the copied
/// scene: kSnapshotMarkerInstance + i, category 0.
constexpr int kSnapshotMarkerInstance = 1000000;

/// A numbered marker as drawn in the snapshot image (pixels from its top-left corner).
struct SnapshotMarker {
  int label = 0;
  double x = 0, y = 0;   ///< centre of the badge (strip) or of the number (view)
  double radius = 0;     ///< badge radius, pixels (0 for the view's numbers)
  bool visible = false;  ///< the marker's head is seen (not hidden by the scene)
};

/// Where the parts sit in the snapshot image.
struct SnapshotLayout {
  int width = 0, height = 0;  ///< of the whole image
  int stripTop = -1;          ///< first row of the panoramic strip, -1 when none (View)
  int stripWidth = 0, stripHeight = 0;
  int viewTop = 0, viewLeft = 0;  ///< the rendered view's top-left corner
  int viewHeight = 0;             ///< its rows (its width = settings.width)
  int compassTop = -1;  ///< first row of the compass strip, -1 when off
  int legendTop = -1;   ///< first row of the legend, -1 when off
  /// Panorama: one badge per candidate, in candidate order, inside the strip.
  std::vector<SnapshotMarker> markers;
  /// The numbers drawn in the view (the visible heads only).
  std::vector<SnapshotMarker> viewMarkers;
};

/// Renders the snapshot. The renderer's scene is replaced by a copy of `scene` with the
/// markers added (and left so; call setScene again to render without them). In the view, a
/// number is drawn at a marker's head only where the head is visible (its marker instance id
/// appears in the rendered label map around the head's projection). Settings (of the view):
/// rgb is forced on and semantic and depth are rendered internally. Throws InvalidArgument on
/// bad settings.
ImageRGB makeSnapshot(Renderer& renderer, std::shared_ptr<const scene::Scene> scene, const CameraPose& pose,
                      const RenderSettings& settings, const std::vector<SnapshotCandidate>& candidates,
                      const SnapshotOptions& options = {}, SnapshotLayout* layout = nullptr);

}  // namespace justask::renderer
