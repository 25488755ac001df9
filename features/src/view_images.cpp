#include "justask/features/view_images.h"

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/progress.h"
#include "justask/features/feature_store.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/renderer/panorama.h"
#include "justask/scene/mesh_io.h"

#include "dataset_scans.h"

namespace justask::features {

const uint8_t* ViewImageSet::find(const std::string& scan, const std::string& viewpoint) const {
  const auto it = index_.find(FeatureStore::key(scan, viewpoint));
  return it == index_.end() ? nullptr : bytes_.data() + it->second * bytesPerViewpoint();
}

void ViewImageSet::add(const std::string& scan, const std::string& viewpoint,
                       const std::vector<renderer::ImageRGB>& views) {
  const std::string key = FeatureStore::key(scan, viewpoint);
  if (index_.count(key)) throw InvalidArgument("rendered views: " + key + " added twice");
  if (views.size() != 36) throw InvalidArgument("rendered views: " + key + " needs 36 views, got " + std::to_string(views.size()));
  for (const auto& v : views) {
    if (v.width != size_ || v.height != size_ || v.data.size() != size_t(size_) * size_t(size_) * 3) {
      throw InvalidArgument("rendered views: " + key + ": a view of " + std::to_string(v.width) + "x" +
                            std::to_string(v.height) + ", expected " + std::to_string(size_) + "x" + std::to_string(size_));
    }
  }
  index_.emplace(key, index_.size());
  for (const auto& v : views) bytes_.insert(bytes_.end(), v.data.begin(), v.data.end());
}

ViewImageSet renderViewImages(const ViewImageOptions& o) {
  if (o.size < 8 || o.size > 1024) throw InvalidArgument("rendered views: size must be in [8, 1024], got " + std::to_string(o.size));
  const std::vector<DatasetScan> list =
      loadDatasetScans(o.dataset, datasetScanNames(o.dataset, o.scans, "rendered views"), "rendered views");
  size_t total = 0;
  for (const auto& sc : list) total += size_t(sc.graph->size());
  renderer::RenderSettings rs;
  rs.width = rs.height = o.size;
  rs.vfov = o.vfovDeg * 3.14159265358979323846 / 180.0;
  rs.validate();
  renderer::BackendRequest req;
  req.backend = o.backend;
  req.threads = o.renderThreads;
  std::unique_ptr<renderer::Renderer> rend = renderer::createRenderer(req);
  ViewImageSet set(o.size);
  ProgressBar bar("render " + std::to_string(total) + " viewpoints", total, o.progress);
  size_t done = 0;
  for (const auto& sc : list) {
    rend->setScene(scene::loadScene(sc.mesh));
    for (int i = 0; i < sc.graph->size(); ++i) {
      const navgraph::Viewpoint& vp = sc.graph->viewpoint(i);
      std::vector<renderer::Frame> frames = renderer::renderDiscretizedViews(*rend, vp.position, rs);
      std::vector<renderer::ImageRGB> views;
      views.reserve(frames.size());
      for (auto& f : frames) views.push_back(std::move(f.rgb));
      set.add(sc.id, vp.id, views);
      bar.update(++done);
    }
  }
  bar.finish();
  return set;
}

}  // namespace justask::features
