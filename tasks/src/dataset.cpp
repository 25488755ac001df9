#include "justask/tasks/dataset.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/core/progress.h"
#include "justask/core/timer.h"
#include "justask/navgraph/graph_builder.h"
#include "justask/navgraph/graph_stats.h"
#include "justask/scene/procedural_house.h"
#include "justask/scene/ray_caster.h"
#include "justask/scene/robot.h"
#include "justask/scene/scene_export.h"
#include "justask/tasks/task_generator.h"

namespace justask::tasks {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

uint64_t mix(uint64_t x) {
  // splitmix64: independent seeds per house.
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

uint64_t houseSeed(uint64_t seed, int index) { return mix(mix(seed) + uint64_t(index)); }

const char* const kSplits[4] = {"train", "val_seen", "val_unseen", "test"};

std::string statsPath(const std::string& out, const std::string& scan) {
  return joinPath(out, "work/" + scan + ".json");
}

// Written into every house's work file; a house whose file has another value (made by an older
// justask, whose graphs could differ) is built again. 2: graphs and tasks from Embree's portable
// kernels (scene::RayKernels), the same on every CPU.
constexpr int kHouseBuilder = 2;

bool houseDone(const std::string& out, const std::string& scan) {
  const std::string path = statsPath(out, scan);
  if (!fs::exists(path)) return false;
  const json work = parseJson(readFile(path), path);
  return work.value("builder", 0) == kHouseBuilder;
}

// Builds one house: scene files, connectivity, tasks. The work file, written last, marks it done.
void buildHouse(const DatasetOptions& o, int index) {
  const std::string scan = datasetScanId(o.seed, index);
  scene::HouseOptions ho;
  ho.seed = houseSeed(o.seed, index);
  ho.scan = scan;
  std::shared_ptr<const scene::Scene> house = scene::generateHouse(ho);
  removeStaleTemporaries(joinPath(o.out, "scans/" + scan));  // a killed run's
  removeStaleTemporaries(joinPath(o.out, "scans/" + scan + "/textures"));
  scene::writeScanFolder(*house, joinPath(o.out, "scans"));
  const scene::Robot robot = scene::defaultRobot();
  navgraph::GraphBuildOptions go;
  go.seed = ho.seed;
  go.threads = 1;  // houses are built in parallel already
  const scene::RayCaster rays(house);
  const navgraph::GraphBuildResult built = navgraph::buildNavGraph(rays, robot, go, scan);
  writeFileAtomic(joinPath(o.out, "connectivity/" + scan + "_connectivity.json"), built.graph->toJson());
  TaskGenOptions to;
  to.paths = o.pathsPerHouse;
  to.seed = ho.seed ^ 0x5a5a5a5aull;
  const auto tasks = generateTasks(*built.graph, *house, rays, to, 1000 * (index + 1));
  json work;
  work["scan"] = scan;
  work["builder"] = kHouseBuilder;
  work["rooms"] = house->rooms.size();
  work["objects"] = house->objects.size();
  work["triangles"] = house->triangleCount();
  work["levels"] = house->levels.size();
  json list = json::array();
  for (const auto& gt : tasks) {
    const R2RTask& t = gt.task;
    list.push_back({{"distance", t.distance}, {"scan", t.scan}, {"path_id", std::stoll(t.pathId)},
                    {"path", t.path}, {"heading", t.heading}, {"instructions", t.instructions}});
  }
  work["tasks"] = std::move(list);
  writeFileAtomic(statsPath(o.out, scan), work.dump() + "\n");
}

}  // namespace

std::string datasetScanId(uint64_t seed, int index) {
  static const char kAlphabet[] = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ";
  uint64_t h = mix(seed * 0x100000001b3ull + uint64_t(index) + 1);
  std::string id;
  for (int k = 0; k < 11; ++k) {
    id += kAlphabet[h % 62];
    h /= 62;
    if (h == 0) h = mix(seed + uint64_t(k) * 7919 + uint64_t(index));
  }
  return id;
}

DatasetSummary generateDataset(const DatasetOptions& o) {
  if (o.out.empty()) throw InvalidArgument("dataset: --out is required");
  if (o.trainHouses < 1) throw InvalidArgument("dataset: need at least one training house, got " + std::to_string(o.trainHouses));
  if (o.unseenHouses < 2) throw InvalidArgument("dataset: need at least two unseen houses (val_unseen and test), got " + std::to_string(o.unseenHouses));
  if (o.extraTrainHouses < 0) throw InvalidArgument("dataset: extra training houses must be 0 or more, got " + std::to_string(o.extraTrainHouses));
  if (o.pathsPerHouse < 2) throw InvalidArgument("dataset: need at least two paths per house");
  if (!(o.valSeenShare > 0 && o.valSeenShare < 1)) throw InvalidArgument("dataset: valSeenShare must be in (0, 1)");
  Stopwatch clock;
  for (const char* sub : {"connectivity", "work", "tasks", "scans"}) removeStaleTemporaries(joinPath(o.out, sub));
  const int total = o.trainHouses + o.unseenHouses + o.extraTrainHouses;
  std::vector<int> todo;
  for (int i = 0; i < total; ++i) {
    if (!houseDone(o.out, datasetScanId(o.seed, i))) todo.push_back(i);
  }
  DatasetSummary s;
  s.housesBuilt = int(todo.size());
  {
    ProgressBar bar("houses", size_t(total), o.progress);
    std::atomic<size_t> next{0}, done{size_t(total) - todo.size()};
    std::mutex m;
    std::exception_ptr error;
    bar.resumeAt(done);
    auto worker = [&] {
      for (size_t k; (k = next.fetch_add(1)) < todo.size();) {
        {
          std::lock_guard<std::mutex> lock(m);
          if (error) return;
        }
        try {
          buildHouse(o, todo[k]);
        } catch (...) {
          std::lock_guard<std::mutex> lock(m);
          if (!error) error = std::current_exception();
          return;
        }
        std::lock_guard<std::mutex> lock(m);
        bar.update(++done);
      }
    };
    int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::max(1, std::min(threads, int(todo.size())));
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
    bar.finish();
  }

  // Splits and the scan list, from the per-house work files (so a resumed run is complete).
  std::string scans;
  json split[4] = {json::array(), json::array(), json::array(), json::array()};
  json testGoals = json::array();
  const int unseenHalf = (o.unseenHouses + 1) / 2;
  for (int i = 0; i < total; ++i) {
    const std::string scan = datasetScanId(o.seed, i);
    const json work = parseJson(readFile(statsPath(o.out, scan)), statsPath(o.out, scan));
    scans += scan + "\n";
    s.houses += 1;
    s.rooms += work.at("rooms").get<int>();
    s.objects += work.at("objects").get<int>();
    s.triangles += work.at("triangles").get<size_t>();
    s.twoFloorHouses += work.at("levels").get<int>() > 1;
    const json& tasks = work.at("tasks");
    const size_t nValSeen = std::max<size_t>(1, size_t(double(tasks.size()) * o.valSeenShare + 0.5));
    const bool unseen = i >= o.trainHouses && i < o.trainHouses + o.unseenHouses;
    for (size_t k = 0; k < tasks.size(); ++k) {
      int which;
      if (!unseen) {
        which = k + nValSeen >= tasks.size() ? 1 : 0;
      } else {
        which = (i - o.trainHouses) < unseenHalf ? 2 : 3;
      }
      if (which == 3) {
        // The public test format: the start only, no distance.
        json t = tasks[k];
        testGoals.push_back(t);
        t.erase("distance");
        t["path"] = json::array({t["path"][0]});
        split[3].push_back(std::move(t));
      } else {
        split[which].push_back(tasks[k]);
      }
      s.paths[which] += 1;
      s.instructions[which] += int(tasks[k].at("instructions").size());
    }
  }
  writeFileAtomic(joinPath(o.out, "connectivity/scans.txt"), scans);
  for (int k = 0; k < 4; ++k) {
    writeFileAtomic(joinPath(o.out, std::string("tasks/R2R_") + kSplits[k] + ".json"), split[k].dump(2) + "\n");
  }
  writeFileAtomic(joinPath(o.out, "tasks/R2R_test_goals.json"), testGoals.dump(2) + "\n");

  const navgraph::GraphStats gs = navgraph::computeGraphStats(navgraph::NavGraphSet::load(joinPath(o.out, "connectivity")));
  s.viewpoints = gs.included;
  s.edges = gs.edges;
  s.meanEdge = gs.meanEdge;
  s.meanDegree = gs.meanDegree;
  s.components = gs.components;
  s.seconds = clock.seconds();
  return s;
}

std::string formatDatasetSummary(const DatasetSummary& s) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "houses %d (%d with two floors), rooms %d, objects %d, triangles %zu\n"
                "viewpoints %d, edges %zu, mean edge %.2f m, mean degree %.2f, components %d\n"
                "paths: train %d, val_seen %d, val_unseen %d, test %d\n"
                "instructions: train %d, val_seen %d, val_unseen %d, test %d\n"
                "built %d houses in this run, %.1f s\n",
                s.houses, s.twoFloorHouses, s.rooms, s.objects, s.triangles, s.viewpoints, s.edges, s.meanEdge,
                s.meanDegree, s.components, s.paths[0], s.paths[1], s.paths[2], s.paths[3], s.instructions[0],
                s.instructions[1], s.instructions[2], s.instructions[3], s.housesBuilt, s.seconds);
  return buf;
}

}  // namespace justask::tasks
