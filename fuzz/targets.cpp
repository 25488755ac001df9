#include "targets.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "justask/agent/model_io.h"
#include "justask/agent/onnx_export.h"
#include "justask/core/error.h"
#include "justask/features/extractor.h"
#include "justask/features/feature_store.h"
#include "justask/navgraph/camera.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/navgraph/sim_script.h"
#include "justask/scene/house_file.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/robot.h"
#include "justask/scene/scene.h"
#include "justask/scene/semantic_json.h"
#include "justask/serve/static_files.h"
#include "justask/tasks/exploration.h"
#include "justask/tasks/metrics.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/tokenizer.h"
#include "justask/tasks/trajectory.h"
#include "justask/serve/api_requests.h"

#ifndef JUSTASK_SOURCE_DIR
#error "JUSTASK_SOURCE_DIR must name the source tree (the page's files for the URL harness)"
#endif

namespace justask::fuzz {

namespace {

namespace fs = std::filesystem;

std::string text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

/// A folder of this process (tmpfs when there is one), removed when the process exits.
struct InputFolder {
  std::string path;
  InputFolder() {
    const char* shm = "/dev/shm";
    const char* tmp = std::getenv("TMPDIR");
    const fs::path base = fs::is_directory(shm) ? fs::path(shm) : fs::path(tmp && *tmp ? tmp : "/tmp");
    path = (base / ("justask_fuzz_" + std::to_string(::getpid()))).string();
    fs::create_directories(path);
  }
  ~InputFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/// The input as a file with extension `ext` in this process's folder, for loaders that read
/// by name.
std::string asFile(const uint8_t* data, size_t size, const std::string& ext) {
  static const InputFolder dir;
  const std::string path = dir.path + "/input" + ext;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + path);
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

// A four-viewpoint corridor a - b - c - d, 2 m apart, for the loaders checked against graphs.
const char* kFixtureConnectivity = R"([
{"image_id":"a","pose":[1,0,0,0,0,1,0,0,0,0,1,1.5,0,0,0,1],"included":true,"height":1.5,
 "visible":[false,true,true,true],"unobstructed":[false,true,false,false]},
{"image_id":"b","pose":[1,0,0,2,0,1,0,0,0,0,1,1.5,0,0,0,1],"included":true,"height":1.5,
 "visible":[true,false,true,true],"unobstructed":[true,false,true,false]},
{"image_id":"c","pose":[1,0,0,4,0,1,0,0,0,0,1,1.5,0,0,0,1],"included":true,"height":1.5,
 "visible":[true,true,false,true],"unobstructed":[false,true,false,true]},
{"image_id":"d","pose":[1,0,0,6,0,1,0,0,0,0,1,1.5,0,0,0,1],"included":true,"height":1.5,
 "visible":[true,true,true,false],"unobstructed":[false,false,true,false]}
])";
const char* kFixtureTasks =
    R"([{"distance":4.0,"scan":"fuzzscan","path_id":1,"path":["a","b","c"],"heading":0.0,)"
    R"("instructions":["walk down the corridor and stop at the third door"]}])";

const std::shared_ptr<const navgraph::NavGraphSet>& fixtureGraphs() {
  static const auto graphs = [] {
    auto set = std::make_shared<navgraph::NavGraphSet>();
    set->add(navgraph::NavGraph::parse("fuzzscan", kFixtureConnectivity, "fixture"));
    return std::shared_ptr<const navgraph::NavGraphSet>(std::move(set));
  }();
  return graphs;
}

const tasks::TaskSet& fixtureTasks() {
  static const tasks::TaskSet t = tasks::TaskSet::parse(kFixtureTasks, "fixture_tasks", fixtureGraphs().get());
  return t;
}

bool connectivity(const uint8_t* data, size_t size) {
  const std::string source = "fuzz_connectivity.json";
  return expectNamedError(source, [&] {
    const auto g = navgraph::NavGraph::parse("fuzzscan", text(data, size), source);
    // What the simulator asks of a graph that loaded: transitions and geodesics.
    const int n = std::min(g->size(), 8);
    for (int i = 0; i < n; ++i) {
      for (const auto& e : g->navigable(i)) {
        if (e.target < 0 || e.target >= g->size()) throw HarnessFailure("navigable target out of range");
      }
      (void)g->distance(i, n - 1);
      (void)g->shortestPath(0, i);
    }
  });
}

bool r2rTasks(const uint8_t* data, size_t size) {
  const std::string source = "fuzz_tasks.json";
  return expectNamedError(source, [&] { (void)tasks::TaskSet::parse(text(data, size), source, fixtureGraphs().get()); });
}

bool vocab(const uint8_t* data, size_t size) {
  const std::string path = asFile(data, size, "_vocab.txt");
  return expectNamedError(path, [&] {
    const auto v = tasks::Vocab::load(path);
    (void)tasks::encodeSentence(v, "walk down the corridor and stop", 80);
  });
}

bool trajectories(const uint8_t* data, size_t size) {
  const std::string path = asFile(data, size, "_trajectories.json");
  return expectNamedError(path, [&] {
    const tasks::Evaluator ev(*fixtureGraphs(), fixtureTasks());
    const auto scores = ev.scoreFile(path, /*requireAll=*/false);
    (void)tasks::Evaluator::summarize(scores);
  });
}

bool interactions(const uint8_t* data, size_t size) {
  const std::string source = "fuzz_interactions.jsonl";
  return expectNamedError(source, [&] { (void)tasks::parseInteractionLog(text(data, size), source); });
}

bool simScript(const uint8_t* data, size_t size) {
  const std::string source = "fuzz_script.jsonl";
  return expectNamedError(source, [&] {
    std::istringstream in(text(data, size));
    std::ostringstream out;
    navgraph::CameraConfig camera;
    (void)navgraph::runSimScript(fixtureGraphs(), in, source, out, camera);
  });
}

bool urdf(const uint8_t* data, size_t size) {
  const std::string source = "fuzz_robot.urdf";
  return expectNamedError(source, [&] { (void)scene::parseRobotUrdf(text(data, size), source); });
}

bool mesh(const uint8_t* data, size_t size, const std::string& ext) {
  const std::string path = asFile(data, size, ext);
  return expectNamedError(path, [&] {
    const auto s = scene::loadScene(path);
    for (const uint32_t i : s->indices) {
      if (i >= s->positions.size()) throw HarnessFailure("a triangle index past the vertices");
    }
  });
}
bool ply(const uint8_t* data, size_t size) { return mesh(data, size, ".ply"); }
bool glb(const uint8_t* data, size_t size) { return mesh(data, size, ".glb"); }
bool obj(const uint8_t* data, size_t size) { return mesh(data, size, ".obj"); }

bool house(const uint8_t* data, size_t size) {
  const std::string path = asFile(data, size, ".house");
  return expectNamedError(path, [&] { (void)scene::parseHouseFile(path); });
}

bool semantic(const uint8_t* data, size_t size) {
  const std::string path = asFile(data, size, "_semantic.json");
  return expectNamedError(path, [&] {
    scene::Scene s;
    scene::readSemanticJson(path, s);
  });
}

bool featureStore(const uint8_t* data, size_t size, const std::string& ext) {
  const std::string path = asFile(data, size, ext);
  return expectNamedError(path, [&] { (void)features::loadFeatureStore(path); });
}
bool tsv(const uint8_t* data, size_t size) { return featureStore(data, size, ".tsv"); }
bool hdf5(const uint8_t* data, size_t size) { return featureStore(data, size, ".h5"); }

bool onnx(const uint8_t* data, size_t size) {
  const std::string path = asFile(data, size, ".onnx");
  return expectNamedError(path, [&] { (void)agent::readOnnx(path); });
}

bool onnxOpenCv(const uint8_t* data, size_t size) {
  const std::string path = asFile(data, size, ".onnx");
  return expectNamedError(path, [&] {
    features::ExtractorOptions o;
    o.model = path;
    o.threads = 1;
    features::FeatureExtractor ex(o);
    (void)ex.dim();
  });
}

bool checkpoint(const uint8_t* data, size_t size) {
  const std::string path = asFile(data, size, ".pt");
  return expectNamedError(path, [&] { (void)agent::loadAgent(path); });
}

bool refused(const serve::Reply& r) {
  if (r.status != 400 || !r.body.contains("field") || !r.body["field"].is_string()) {
    throw HarnessFailure("a refused request without a 400 naming the field: " + r.body.dump());
  }
  return false;
}

bool serveCreate(const uint8_t* data, size_t size) {
  const auto r = serve::parseCreateRequest(text(data, size));
  if (const auto* e = std::get_if<serve::Reply>(&r)) return refused(*e);
  const auto& c = std::get<serve::CreateRequest>(r);
  if (c.epsilon && !(*c.epsilon >= 0 && *c.epsilon <= 1)) throw HarnessFailure("epsilon outside [0, 1] accepted");
  return true;
}

bool serveAnswer(const uint8_t* data, size_t size) {
  const auto r = serve::parseAnswerRequest(text(data, size));
  if (const auto* e = std::get_if<serve::Reply>(&r)) return refused(*e);
  const auto& a = std::get<serve::AnswerRequest>(r);
  if (a.seconds != -1 && !(a.seconds >= 0 && a.seconds < 86400)) throw HarnessFailure("seconds outside [0, 86400) accepted");
  return true;
}

bool urlPath(const uint8_t* data, size_t size) {
  static const std::string root = std::string(JUSTASK_SOURCE_DIR) + "/serve/web";
  static const fs::path canonicalRoot = fs::canonical(root);
  const auto file = serve::resolveStaticPath(root, text(data, size));
  if (!file) return false;
  // What it serves is a regular file under the page's folder, of a type the app serves.
  std::error_code ec;
  const fs::path real = fs::canonical(*file, ec);
  if (ec || !fs::is_regular_file(real)) throw HarnessFailure("served something that is not a file: " + *file);
  const std::string r = real.string(), base = canonicalRoot.string() + "/";
  if (r.compare(0, base.size(), base) != 0) throw HarnessFailure("served a file outside the page's folder: " + r);
  if (serve::staticContentType(*file).empty()) throw HarnessFailure("served a file of no known type: " + r);
  return true;
}

}  // namespace

bool expectNamedError(const std::string& source, const std::function<void()>& load) {
  try {
    load();
    return true;
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.find(source) == std::string::npos) {
      throw HarnessFailure("the error does not name the input " + source + ": " + message);
    }
    return false;
  }
}

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"connectivity", "navgraph::NavGraph::parse (Matterport connectivity JSON)", connectivity},
      {"tasks", "tasks::TaskSet::parse (R2R task JSON, checked against a graph)", r2rTasks},
      {"vocab", "tasks::Vocab::load (vocabulary text)", vocab},
      {"trajectories", "tasks::Evaluator::scoreFile (trajectory JSON, scored)", trajectories},
      {"interactions", "tasks::parseInteractionLog (interaction log JSON lines)", interactions},
      {"sim_script", "navgraph::runSimScript (`justask sim` JSON lines)", simScript},
      {"urdf", "scene::parseRobotUrdf (robot URDF)", urdf},
      {"ply", "scene::loadScene (.ply: justask's check, then assimp)", ply},
      {"glb", "scene::loadScene (.glb: node-tree check, then assimp)", glb},
      {"obj", "scene::loadScene (.obj through assimp)", obj},
      {"house", "scene::parseHouseFile (Matterport .house)", house},
      {"semantic", "scene::readSemanticJson (semantic sidecar)", semantic},
      {"tsv", "features::loadFeatureStore (.tsv, the R2R feature TSV)", tsv},
      {"hdf5", "features::loadFeatureStore (.h5)", hdf5},
      {"onnx", "agent::readOnnx (ONNX into a NetSpec)", onnx},
      {"onnx_opencv", "features::FeatureExtractor (ONNX through OpenCV DNN)", onnxOpenCv},
      {"checkpoint", "agent::loadAgent (agent weights: libtorch archive + JSON)", checkpoint},
      {"serve_create", "serve::parseCreateRequest (POST /api/sessions body)", serveCreate},
      {"serve_answer", "serve::parseAnswerRequest (POST /api/sessions/ID/answer body)", serveAnswer},
      {"url_path", "serve::resolveStaticPath (the page's URL paths)", urlPath},
  };
  return all;
}

const Target* findTarget(const std::string& name) {
  for (const auto& t : targets()) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

}  // namespace justask::fuzz
