#pragma once
// The asking snapshot: the agent's current view with every navigable candidate drawn as a
// numbered 3D marker standing on the floor (occluded by the scene through the renderer's
// depth test), a compass strip with the agent's heading and the candidates' directions,
// and a legend (number, relative heading, distance). This is the picture a person sees
// when the agent asks. World frame z-up, metres; headings clockwise from +y.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "justask/renderer/renderer.h"

namespace justask::renderer {

/// A navigable candidate to mark: plain data from the caller (the renderer knows no graph;
/// train/question_snapshots.h makes these from a simulator state's navigable locations).
struct SnapshotCandidate {
  int label = 0;            ///< number drawn on the marker (e.g. the action index)
  double x = 0, y = 0, z = 0;  ///< floor point under the candidate, world metres
  std::string viewpointId;  ///< for the legend / caller's bookkeeping
};

/// How the snapshot looks.
struct SnapshotOptions {
  double markerHeight = 1.0;   ///< pole height above the floor point, metres
  double markerRadius = 0.03;  ///< pole radius, metres
  double headSize = 0.16;      ///< side of the cube on top of the pole, metres
  bool compass = true;         ///< compass strip below the view
  bool legend = true;          ///< legend lines below the view (or the compass)
  double fontScale = 0.0;      ///< cv::putText scale, 0 = from the image height
};

/// Marker colour of candidate `label` (RGB 0..255, saturated, distinct for labels 1..8).
std::array<uint8_t, 3> snapshotMarkerColor(int label);
/// Instance id the marker triangles of candidate number `i` (0-based) carry in the copied
/// scene: kSnapshotMarkerInstance + i, category 0.
constexpr int kSnapshotMarkerInstance = 1000000;

/// Where the view sits in the snapshot: the top `viewHeight` rows (width = settings.width)
/// are the rendered view; the compass and legend panel follows below.
struct SnapshotLayout {
  int viewHeight = 0;
  int compassTop = -1;  ///< first row of the compass strip, -1 when off
  int legendTop = -1;   ///< first row of the legend, -1 when off
};

/// Renders the snapshot. The renderer's scene is replaced by a copy of `scene` with the
/// markers added (and left so; call setScene again to render without them). A number is
/// drawn at a marker's head only where the head is visible (its marker instance id appears
/// in the rendered label map around the head's projection). Settings: rgb is forced on and
/// semantic and depth are rendered internally. Throws InvalidArgument on bad settings.
ImageRGB makeSnapshot(Renderer& renderer, std::shared_ptr<const scene::Scene> scene, const CameraPose& pose,
                      const RenderSettings& settings, const std::vector<SnapshotCandidate>& candidates,
                      const SnapshotOptions& options = {}, SnapshotLayout* layout = nullptr);

}  // namespace justask::renderer
