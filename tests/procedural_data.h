#pragma once
// The data of the data-driven tests (training, asking, speaker, exploration): a tiny procedural
// dataset that the project makes itself, always there, and the real R2R data of ../shared/data
// where that is there. JUSTASK_DATA_TEST runs one test body on both.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "justask/navgraph/nav_graph.h"
#include "justask/tasks/dataset.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/tokenizer.h"
#include "test_util.h"

namespace justask::testing {

/// The files a data-driven test reads.
struct DataSource {
  std::string name;          ///< "procedural" or "r2r"
  std::string connectivity;  ///< the <scan>_connectivity.json files
  std::string tasks;         ///< an R2R task file whose scans are all in `connectivity`
  std::string vocab;         ///< a vocabulary file covering the task file's instructions
};

/// R2R's val_seen with the Matterport graphs and R2R's training vocabulary (../shared/data).
inline DataSource r2rData() {
  return {"r2r", connectivityDir(), r2rDir() + "/R2R_val_seen.json", r2rDir() + "/train_vocab.txt"};
}

// The angle in degrees between the moves from `a` to `b` and from `a` to `c`.
inline double moveAngle(const navgraph::NavGraph& g, int a, int b, int c) {
  const navgraph::Vec3& p = g.viewpoint(a).position;
  const navgraph::Vec3 u = g.viewpoint(b).position - p, v = g.viewpoint(c).position - p;
  const double cosine = u.dot(v) / std::sqrt(u.squaredNorm() * v.squaredNorm());
  return std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / M_PI;
}

/// Whether a blind agent (candidates told apart by their angles alone) can learn `t` by heart:
/// each move of the path at least 10 degrees from every other move there, and no two moves
/// anywhere on the path in the same direction (within a degree: the same angle features).
inline bool blindLearnable(const navgraph::NavGraph& g, const tasks::R2RTask& t) {
  for (size_t k = 0; k < t.path.size(); ++k) {
    const int a = g.index(t.path[k]), next = k + 1 < t.path.size() ? g.index(t.path[k + 1]) : -1;
    const auto moves = g.neighbors(a);
    for (const auto& m : moves) {
      for (const auto& n : moves) {
        if (m.index == n.index) continue;
        const double angle = moveAngle(g, a, m.index, n.index);
        if (angle < 1.0 || (m.index == next && angle < 10.0)) return false;
      }
    }
  }
  return true;
}

/// The training split of a procedural dataset of four training houses (plus the two unseen
/// houses every dataset has, not used), 21 or 22 paths (3 instructions each) per house, in the
/// order below, and the vocabulary of its instructions (no features: the agents are blind). Built
/// once per build of the test binary, next to it (the test processes of one ctest run share it: the
/// first builds it under a file lock, the others wait and read it); a relinked binary builds it
/// again.
inline const DataSource& proceduralData() {
  static const DataSource d = [] {
    namespace fs = std::filesystem;
    const fs::path exe = fs::read_symlink("/proc/self/exe");
    const std::string dir = (exe.parent_path() / "procedural_data" / exe.filename()).string();
    fs::create_directories(dir);
    const std::string stamp = std::to_string(fs::last_write_time(exe).time_since_epoch().count());
    struct Lock {  // held until built (or failed), by the test processes of this binary
      int fd;
      ~Lock() { ::close(fd); }
    } lock{::open((dir + "/.lock").c_str(), O_CREAT | O_RDWR, 0644)};
    if (lock.fd < 0 || ::flock(lock.fd, LOCK_EX) != 0)
      throw std::runtime_error("cannot lock " + dir + "/.lock");
    const std::string data = dir + "/dataset", vocab = dir + "/vocab.txt",
                      done = dir + "/built_for";
    std::string built;
    std::getline(std::ifstream(done), built);
    if (built != stamp) {
      fs::remove_all(data);
      tasks::DatasetOptions o;
      o.out = data;
      o.trainHouses = 4;
      o.unseenHouses = 2;
      o.pathsPerHouse = 24;
      o.threads = 1;  // ctest runs the tests in parallel already
      o.progress = false;
      tasks::generateDataset(o);
      fs::remove_all(data + "/scans");  // the meshes (most of the 56 MB): no test here renders
      const auto train = tasks::TaskSet::load(data + "/tasks/R2R_train.json");
      // The fixtures take the first few paths of the file: first the paths that a blind agent
      // can learn by heart (the grid-like procedural graphs have neighbours in a row, which
      // only the exact angle tells apart; R2R's first val_seen paths have none), then the
      // others; each group the houses in turn, as consecutive R2R paths are mostly in
      // different scans.
      const auto graphs = navgraph::NavGraphSet::load(data + "/connectivity");
      std::map<std::string, std::vector<const tasks::R2RTask*>> groups[2];  // clear, others
      for (const auto& t : train.tasks())
        groups[blindLearnable(graphs.get(t.scan), t) ? 0 : 1][t.scan].push_back(&t);
      tasks::TaskSet mixed;
      for (const auto& byScan : groups) {
        for (size_t k = 0, added = 1; added > 0; ++k) {
          added = 0;
          for (const auto& [scan, list] : byScan) {
            if (k < list.size()) mixed.add(*list[k]), ++added;
          }
        }
      }
      size_t learnable = 0;
      for (const auto& [scan, list] : groups[0]) learnable += list.size();
      if (learnable < 4)
        throw std::runtime_error("the procedural test dataset has too few paths for a blind agent");
      mixed.save(dir + "/tasks.json");
      tasks::buildVocab(train.allInstructions(), 1).save(vocab);
      std::ofstream(done) << stamp << "\n";
    }
    return DataSource{"procedural", data + "/connectivity", dir + "/tasks.json", vocab};
  }();
  return d;
}

}  // namespace justask::testing

/// A test whose body runs on data: `suite.name` on the procedural dataset, always, and
/// `suite##OnR2R.name` on the real R2R data, skipped (visibly) without ../shared/data. The body
/// follows the macro, as a function body with `const DataSource& data`.
#define JUSTASK_DATA_TEST(suite, name)                                        \
  void suite##_##name(const ::justask::testing::DataSource& data);            \
  TEST(suite, name) { suite##_##name(::justask::testing::proceduralData()); } \
  TEST(suite##OnR2R, name) {                                                  \
    JUSTASK_REQUIRE_SHARED_DATA();                                            \
    suite##_##name(::justask::testing::r2rData());                            \
  }                                                                           \
  void suite##_##name(const ::justask::testing::DataSource& data)
