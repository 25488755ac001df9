#include "justask/tasks/task_generator.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/mpcat40.h"
#include "justask/scene/semantic_json.h"
#include "justask/tasks/dataset.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/tokenizer.h"
#include "navgraph/sim_fixtures.h"
#include "test_util.h"

namespace justask::tasks {
using namespace justask::navgraph;
namespace {

using scene::MeshBuilder;
using scene::Scene;
using scene::SemanticIds;

// A bedroom (x 0..4) next to a kitchen (x 4..8), a bed and a fridge, and a straight graph of
// five viewpoints along y = 2 from the bed to the fridge.
struct TwoRooms {
  std::shared_ptr<const Scene> scene;
  std::shared_ptr<const NavGraph> graph;
};

TwoRooms twoRooms() {
  auto s = std::make_shared<Scene>();
  s->name = "tworooms";
  MeshBuilder mb(*s);
  const int mat = mb.addMaterial({"grey", {0.5f, 0.5f, 0.5f}, -1});
  const int floorCat = scene::mpcat40Index("floor");
  mb.addQuad({0, 0, 0}, {8, 0, 0}, {8, 4, 0}, {0, 4, 0}, mat, SemanticIds{floorCat, -1, -1});
  const char* types[2] = {"bedroom", "kitchen"};
  for (int r = 0; r < 2; ++r) {
    scene::Room room;
    room.index = r;
    room.code = scene::regionCode(types[r]);
    room.type = types[r];
    const float x0 = 4.0f * float(r), x1 = x0 + 4.0f;
    room.polygon = {{x0, 0}, {x1, 0}, {x1, 4}, {x0, 4}};
    room.box.min = {x0, 0, 0};
    room.box.max = {x1, 4, 2.6f};
    s->rooms.push_back(room);
  }
  auto object = [&](const char* cat, int room, float x, float y, float hx, float hy, float h) {
    scene::SceneObject o;
    o.index = int(s->objects.size());
    o.room = room;
    o.categoryName = cat;
    o.category = scene::mpcat40Index(cat);
    o.center = {x, y, h / 2};
    o.halfSize = {hx, hy, h / 2};
    mb.addBox(x, y, 0, hx, hy, h, 0, mat, SemanticIds{o.category, o.index, room});
    s->objects.push_back(o);
  };
  object("bed", 0, 1.0f, 0.8f, 0.9f, 0.6f, 0.5f);
  object("appliances", 1, 7.4f, 3.4f, 0.4f, 0.4f, 1.8f);
  s->finalize();
  std::vector<Viewpoint> vps;
  const double xs[5] = {1.0, 2.5, 4.0, 5.5, 7.0};
  for (int i = 0; i < 5; ++i) vps.push_back(fixtures::makeViewpoint("v" + std::to_string(i), xs[i], 2.0, 1.5));
  std::vector<uint8_t> unob(25, 0);
  for (int i = 0; i + 1 < 5; ++i) unob[size_t(i * 5 + i + 1)] = unob[size_t((i + 1) * 5 + i)] = 1;
  return {s, NavGraph::fromData("tworooms", std::move(vps), std::move(unob))};
}

// Every room an instruction names contains a viewpoint of the path, and every object it names
// is within `radius` of one.
void checkMentions(const GeneratedTask& gt, const NavGraph& g, const Scene& s, double radius) {
  std::vector<int> path;
  for (const auto& id : gt.task.path) path.push_back(g.index(id));
  for (size_t k = 0; k < gt.mentions.size(); ++k) {
    for (const Mention& m : gt.mentions[k]) {
      bool ok = false;
      for (int v : path) {
        const Vec3& p = g.viewpoint(v).position;
        if (m.kind == Mention::Room) {
          ok = ok || roomAt(s, p.x(), p.y(), g.viewpoint(v).floorHeight()) == m.index;
        } else {
          const auto& c = s.objects[size_t(m.index)].center;
          ok = ok || std::hypot(c.x() - p.x(), c.y() - p.y()) <= radius;
        }
      }
      EXPECT_TRUE(ok) << gt.task.instructions[k] << " names " << (m.kind == Mention::Room ? "room " : "object ")
                      << m.index << " that the path does not pass";
    }
  }
}

TEST(TaskGenerator, NamesWhatThePathPasses) {
  const TwoRooms f = twoRooms();
  const scene::RayCaster rays(f.scene);
  TaskGenOptions o;
  o.paths = 2;
  o.minEdges = 4;
  o.vagueShare = 0;
  const auto tasks = generateTasks(*f.graph, *f.scene, rays, o, 100);
  ASSERT_EQ(tasks.size(), 2u);  // v0 -> v4 and v4 -> v0
  for (const auto& gt : tasks) {
    EXPECT_EQ(gt.task.instructions.size(), 3u);
    EXPECT_EQ(gt.task.path.size(), 5u);
    EXPECT_NEAR(gt.task.distance, 6.0, 1e-9);
    checkMentions(gt, *f.graph, *f.scene, o.objectRadius);
    const bool toKitchen = gt.task.path.back() == "v4";
    std::string all;
    for (const auto& s : gt.task.instructions) all += s + " | ";
    // Entering the other room is always said; the goal landmark is the object there.
    EXPECT_NE(all.find(toKitchen ? "kitchen" : "bedroom"), std::string::npos) << all;
    const bool landmark = toKitchen ? (all.find("fridge") != std::string::npos || all.find("refrigerator") != std::string::npos)
                                    : all.find("bed") != std::string::npos;
    EXPECT_TRUE(landmark) << all;
    // The goal landmark is for the end: never passed on the way.
    EXPECT_EQ(all.find(toKitchen ? "past the fridge" : "past the bed"), std::string::npos) << all;
    EXPECT_EQ(all.find(toKitchen ? "past the refrigerator" : "past the bed"), std::string::npos) << all;
    for (const auto& s : gt.task.instructions) {
      EXPECT_TRUE(std::isupper(static_cast<unsigned char>(s[0]))) << s;
      EXPECT_EQ(s.back(), '.') << s;
    }
  }
  EXPECT_EQ(tasks[0].task.pathId, "100");
  // Deterministic.
  const auto again = generateTasks(*f.graph, *f.scene, rays, o, 100);
  for (size_t i = 0; i < tasks.size(); ++i) EXPECT_EQ(again[i].task.instructions, tasks[i].task.instructions);
  // Impossible limits: a clear error.
  o.minEdges = 9;
  o.maxEdges = 9;
  EXPECT_NE(justask::testing::messageOf<InvalidArgument>([&] { generateTasks(*f.graph, *f.scene, rays, o, 1); })
                .find("no path with 9 to 9 edges"),
            std::string::npos);
}

TEST(TaskGenerator, VagueInstructionsOnAmbiguousRooms) {
  TwoRooms f = twoRooms();
  auto s = std::make_shared<Scene>(*f.scene);
  s->rooms[0].code = 'k';
  s->rooms[0].type = "kitchen";  // two kitchens: "go into the kitchen" is ambiguous
  const scene::RayCaster rays(s);
  TaskGenOptions o;
  o.paths = 2;
  o.minEdges = 4;
  o.vagueShare = 1.0;
  const auto tasks = generateTasks(*f.graph, *s, rays, o, 1);
  for (const auto& gt : tasks) {
    for (size_t k = 0; k < gt.task.instructions.size(); ++k) {
      EXPECT_TRUE(gt.vague[k]);
      EXPECT_NE(gt.task.instructions[k].find("kitchen"), std::string::npos) << gt.task.instructions[k];
    }
  }
}

TEST(TaskGenerator, RoomAtUsesPolygonsAndLevels) {
  const TwoRooms f = twoRooms();
  EXPECT_EQ(roomAt(*f.scene, 1, 1, 0), 0);
  EXPECT_EQ(roomAt(*f.scene, 6, 1, 0), 1);
  EXPECT_EQ(roomAt(*f.scene, 9, 1, 0), -1);
  EXPECT_EQ(roomAt(*f.scene, 1, 1, 3.0), -1);  // a floor above the rooms
}

}  // namespace
}  // namespace justask::navgraph

namespace justask::tasks {
using namespace justask::navgraph;
namespace {

std::string slurp(const std::string& path) { return readFile(path); }

// A small dataset: every split is written in the R2R layout, every task loads against the
// graphs, every named room or object exists along its path (checked against the semantic JSON
// sidecar that was written with the meshes), and a rerun after losing a house rebuilds it
// byte for byte.
TEST(Dataset, SmallDatasetIsCompleteConsistentAndResumable) {
  const std::string out = justask::testing::freshDir("dataset");
  DatasetOptions o;
  o.out = out;
  o.trainHouses = 2;
  o.unseenHouses = 2;
  o.pathsPerHouse = 8;
  o.progress = false;
  const DatasetSummary s = generateDataset(o);
  EXPECT_EQ(s.houses, 4);
  EXPECT_EQ(s.housesBuilt, 4);
  EXPECT_EQ(s.components, 4);  // one connected graph per house
  EXPECT_GT(s.meanEdge, 1.5);
  EXPECT_LT(s.meanEdge, 3.0);
  const auto graphs = NavGraphSet::load(out + "/connectivity");
  ASSERT_EQ(graphs.size(), 4);
  std::set<std::string> trainScans, unseenScans;
  for (const char* split : {"train", "val_seen", "val_unseen"}) {
    const TaskSet ts = TaskSet::load(out + "/tasks/R2R_" + std::string(split) + ".json", &graphs);
    EXPECT_FALSE(ts.tasks().empty()) << split;
    for (const auto& t : ts.tasks()) {
      (std::string(split) == "val_unseen" ? unseenScans : trainScans).insert(t.scan);
      EXPECT_GE(t.path.size(), 5u);
      EXPECT_LE(t.path.size(), 7u);
      EXPECT_GE(t.distance, 5.0);
      EXPECT_LE(t.distance, 20.0);
      EXPECT_EQ(t.instructions.size(), 3u);
    }
  }
  for (const auto& scan : unseenScans) EXPECT_EQ(trainScans.count(scan), 0u) << scan;
  const TaskSet test = TaskSet::load(out + "/tasks/R2R_test.json", &graphs);
  for (const auto& t : test.tasks()) EXPECT_FALSE(t.hasGoal());
  EXPECT_EQ(TaskSet::load(out + "/tasks/R2R_test_goals.json", &graphs).tasks().size(), test.tasks().size());

  // Mentions, checked against the sidecar on disk.
  const std::string scan = graphs.at(0).scan();
  Scene sc;
  sc.name = scan;
  scene::readSemanticJson(out + "/scans/" + scan + "/" + scan + "_semantic.json", sc);
  EXPECT_GE(sc.rooms.size(), 6u);
  TaskGenOptions to;
  to.paths = 10;
  // The ray caster needs the geometry: load it from the dataset's own files.
  auto loaded = scene::loadScene(out + "/scans/" + scan + "/" + scan + ".glb");
  EXPECT_EQ(loaded->rooms.size(), sc.rooms.size());
  const scene::RayCaster rays(loaded);
  for (const auto& gt : generateTasks(graphs.at(0), *loaded, rays, to, 1)) {
    checkMentions(gt, graphs.at(0), sc, to.objectRadius);
  }

  // Resume: lose one house's work (as if killed before it finished) and rerun.
  const std::string train = slurp(out + "/tasks/R2R_train.json");
  const std::string conn = slurp(out + "/connectivity/" + scan + "_connectivity.json");
  std::filesystem::remove(out + "/work/" + scan + ".json");
  std::filesystem::remove(out + "/connectivity/" + scan + "_connectivity.json");
  const DatasetSummary again = generateDataset(o);
  EXPECT_EQ(again.housesBuilt, 1);
  EXPECT_EQ(slurp(out + "/tasks/R2R_train.json"), train);
  EXPECT_EQ(slurp(out + "/connectivity/" + scan + "_connectivity.json"), conn);
  // A house built by an older justask (its work file without this builder's version, so its
  // graph may differ) is built again; the others are kept.
  const std::string workFile = out + "/work/" + graphs.at(1).scan() + ".json";
  nlohmann::json work = nlohmann::json::parse(slurp(workFile));
  ASSERT_TRUE(work.contains("builder"));
  work.erase("builder");
  { std::ofstream(workFile) << work.dump(); }
  EXPECT_EQ(generateDataset(o).housesBuilt, 1);
  EXPECT_EQ(slurp(out + "/tasks/R2R_train.json"), train);
  EXPECT_TRUE(nlohmann::json::parse(slurp(workFile)).contains("builder"));
  // Nothing half-written is left behind.
  for (const auto& e : std::filesystem::recursive_directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
}

// Extra training houses come after the unseen ones: adding them to a built dataset builds only
// them and leaves val_unseen and test as they were; their tasks go to train and val_seen.
TEST(Dataset, ExtraTrainingHousesLeaveTheUnseenSplitsAsTheyWere) {
  const std::string out = justask::testing::freshDir("dataset_extra");
  DatasetOptions o;
  o.out = out;
  o.trainHouses = 1;
  o.unseenHouses = 2;
  o.pathsPerHouse = 4;
  o.progress = false;
  generateDataset(o);
  const std::string unseen = slurp(out + "/tasks/R2R_val_unseen.json"), test = slurp(out + "/tasks/R2R_test.json");
  const std::string train = slurp(out + "/tasks/R2R_train.json");
  o.extraTrainHouses = 1;
  const DatasetSummary s = generateDataset(o);
  EXPECT_EQ(s.houses, 4);
  EXPECT_EQ(s.housesBuilt, 1);
  EXPECT_EQ(slurp(out + "/tasks/R2R_val_unseen.json"), unseen);
  EXPECT_EQ(slurp(out + "/tasks/R2R_test.json"), test);
  const auto graphs = NavGraphSet::load(out + "/connectivity");
  const std::string extra = datasetScanId(o.seed, 3);
  std::set<std::string> trainScans, seenScans;
  const TaskSet trainTasks = TaskSet::load(out + "/tasks/R2R_train.json", &graphs);
  const TaskSet seenTasks = TaskSet::load(out + "/tasks/R2R_val_seen.json", &graphs);
  for (const auto& t : trainTasks.tasks()) trainScans.insert(t.scan);
  for (const auto& t : seenTasks.tasks()) seenScans.insert(t.scan);
  EXPECT_EQ(trainScans, (std::set<std::string>{datasetScanId(o.seed, 0), extra}));
  EXPECT_EQ(seenScans, trainScans);
  EXPECT_GT(slurp(out + "/tasks/R2R_train.json").size(), train.size());
  o.extraTrainHouses = -1;
  EXPECT_NE(justask::testing::messageOf<InvalidArgument>([&] { generateDataset(o); }).find("extra training houses"),
            std::string::npos);
}

TEST(Dataset, BadOptions) {
  DatasetOptions o;
  o.out = justask::testing::freshDir("dataset_bad");
  o.unseenHouses = 1;
  EXPECT_NE(justask::testing::messageOf<InvalidArgument>([&] { generateDataset(o); }).find("two unseen houses"),
            std::string::npos);
  EXPECT_EQ(datasetScanId(1, 0).size(), 11u);
  EXPECT_NE(datasetScanId(1, 0), datasetScanId(1, 1));
  EXPECT_EQ(datasetScanId(7, 3), datasetScanId(7, 3));
}

}  // namespace
}  // namespace justask::navgraph
