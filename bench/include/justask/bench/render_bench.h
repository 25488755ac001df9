#pragma once
// `justask bench render`: views/s per backend at 224x224 and 640x480 (vfov 60 degrees), for a
// procedural house and a stress scene of more than 1M triangles, single views and 36-view
// panoramas.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "justask/core/bench_table.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/scene.h"

namespace justask::bench {

struct RenderBenchOptions {
  std::vector<renderer::Backend> backends{renderer::Backend::Embree, renderer::Backend::OSMesa,
                                          renderer::Backend::EGL};
  double seconds = 1.0;  ///< measuring time per figure, seconds (at least one render each)
  uint64_t seed = 1;     ///< procedural house seed
  int threads = 0;       ///< Embree worker threads, 0 = all cores
};

/// The stress scene: the house with every triangle split into 4 (midpoint subdivision, all
/// attributes interpolated, so it renders the same image) until it has at least
/// `minTriangles` triangles.
std::shared_ptr<const scene::Scene> subdividedScene(const scene::Scene& base, size_t minTriangles);

/// Camera poses 1.5 m above the floor of random rooms (0.4 m from the walls), random heading,
/// elevation 0. Deterministic from the seed.
std::vector<renderer::CameraPose> roomPoses(const scene::Scene& house, size_t count, uint64_t seed);

/// Runs the benchmark; a backend that cannot start is reported in the settings, not measured.
BenchReport runRenderBench(const RenderBenchOptions& options);

}  // namespace justask::bench
