#include "sessions.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <optional>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "justask/core/append_log.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/timer.h"
#include "justask/navgraph/camera.h"
#include "justask/renderer/image.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/snapshot.h"
#include "justask/scene/mesh_io.h"
#include "justask/tasks/exploration.h"
#include "justask/tasks/metrics.h"
#include "justask/train/evaluate.h"
#include "justask/train/runs.h"
#include "justask/train/world.h"

namespace justask::serve {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStep = kPi / 6;  // 30 degrees

std::string randomHex(int digits) {
  static std::mutex m;
  static std::mt19937_64 rng{std::random_device{}() ^ uint64_t(std::chrono::steady_clock::now().time_since_epoch().count())};
  std::lock_guard<std::mutex> lock(m);
  static const char* kHex = "0123456789abcdef";
  std::string s;
  for (int i = 0; i < digits; ++i) s += kHex[rng() % 16];
  return s;
}

bool validId(const std::string& id) {
  return id.size() == 16 && std::all_of(id.begin(), id.end(), [](char c) { return std::isxdigit(uint8_t(c)) != 0; });
}

// The vocabulary beside an agent file: the one *vocab.txt there.
std::string vocabBeside(const std::string& agent) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(agent).parent_path().empty() ? "." : fs::path(agent).parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() >= 9 && name.compare(name.size() - 9, 9, "vocab.txt") == 0) found.push_back(e.path().string());
  }
  if (found.size() != 1) {
    throw InvalidArgument("--vocab not given and " + std::to_string(found.size()) + " *vocab.txt files beside " + agent);
  }
  return found[0];
}

/// What one answer said (a journal line).
struct Answer {
  int question = 0;
  int label = 0;          // 0 = STOP, k = candidate k (action k - 1)
  bool dontKnow = false;
  double seconds = -1;    // the person's time to answer
  std::string viewpoint;  // where it was asked
  nlohmann::json toJson() const {
    json j = {{"question", question}, {"label", label}, {"dont_know", dontKnow}, {"viewpoint", viewpoint}};
    if (seconds >= 0) j["seconds"] = seconds;
    return j;
  }
};

struct Candidate {
  int label = 0;
  std::string viewpoint;
  double heading = 0;   // relative to the agent's heading, degrees, right positive
  double distance = 0;  // metres
};

/// The question being asked, as the page shows it.
struct Asked {
  int number = -1;
  int vp = 0;
  double heading = 0, elevation = 0;  // radians
  std::vector<Candidate> candidates;
  std::vector<std::string> path;      // viewpoint ids so far
  std::string jpeg;                    // the asking snapshot
  renderer::SnapshotLayout layout;
};

struct Closing {};  // thrown into a worker's rollout when the server shuts down

enum class Phase { Idle, Running, Asking, Finished, Failed };

const char* phaseName(Phase p) {
  switch (p) {
    case Phase::Idle: return "idle";
    case Phase::Running: return "running";
    case Phase::Asking: return "asking";
    case Phase::Finished: return "finished";
    case Phase::Failed: return "failed";
  }
  return "?";
}

struct Session {
  std::string id, episode, policy;  // policy: asa, mc, base, person
  double epsilon = 0.5;
  int episodeIndex = 0;             // into the world tasks' episodes
  std::string created;
  std::vector<Answer> answers;      // the journal
  bool logged = false;              // its record is in the interaction log

  std::mutex m;
  std::condition_variable cv;
  Phase phase = Phase::Idle;
  std::thread worker;
  Asked asked;
  Stopwatch askedAt;
  std::optional<int> pending;       // the action of the answer just given
  bool closing = false;
  std::string error;
  json summary;
  int finalVp = -1;
};

}  // namespace

struct SessionManager::Impl {
  ServeOptions o;
  train::World world;
  train::WorldTasks tasks;
  std::string sessionsDir, logPath;

  std::mutex sessionsMutex;
  std::map<std::string, std::unique_ptr<Session>> sessions;
  std::mutex logMutex;

  std::mutex renderMutex;
  std::unique_ptr<renderer::Renderer> backend;  // Embree, shared under renderMutex
  std::map<std::string, std::shared_ptr<const scene::Scene>> scenes;

  explicit Impl(const ServeOptions& options) : o(options) {
    if (o.dataset.empty()) throw InvalidArgument("serve: --dataset is required");
    if (o.agent.empty()) throw InvalidArgument("serve: --agent is required");
    train::WorldOptions wo;
    wo.graphs = joinPath(o.dataset, "connectivity");
    wo.vocab = o.vocab.empty() ? vocabBeside(o.agent) : o.vocab;
    wo.features = o.features;
    if (o.pixels) wo.pixels = o.dataset;
    world = train::loadWorld(wo);
    const std::string taskFile = o.tasks.empty() ? joinPath(o.dataset, "tasks/R2R_val_unseen.json") : o.tasks;
    tasks = train::loadWorldTasks(world, taskFile, 80, !o.features.empty());
    if (tasks.episodes.empty()) throw InvalidArgument(taskFile + ": no episodes");
    // The agent files are checked now, so that a bad one fails at start, not in a session.
    train::loadCheckedAgent(o.agent, world, "asa");
    if (!o.baseAgent.empty()) train::loadCheckedAgent(o.baseAgent, world, "");
    sessionsDir = joinPath(o.state, "sessions");
    logPath = joinPath(o.state, "interactions.jsonl");
    fs::create_directories(sessionsDir);
    backend = renderer::createRenderer(renderer::BackendRequest{renderer::Backend::Embree});
    loadSessions();
  }

  ~Impl() { shutdown(); }

  void shutdown() {
    std::vector<Session*> all;
    {
      std::lock_guard<std::mutex> lock(sessionsMutex);
      for (auto& [id, s] : sessions) all.push_back(s.get());
    }
    for (Session* s : all) {
      {
        std::lock_guard<std::mutex> lock(s->m);
        s->closing = true;
      }
      s->cv.notify_all();
      if (s->worker.joinable()) s->worker.join();
    }
  }

  // ---- sessions on disk ----

  std::string metaPath(const std::string& id) const { return joinPath(sessionsDir, id + ".json"); }
  std::string journalPath(const std::string& id) const { return joinPath(sessionsDir, id + ".answers.jsonl"); }
  std::string donePath(const std::string& id) const { return joinPath(sessionsDir, id + ".logged"); }

  void loadSessions() {
    std::error_code ec;
    // A kill inside an append leaves a torn last line: cut off (with a message) before the next
    // record is appended to it. A kill between the log's append and the .logged mark leaves a
    // session logged but unmarked: the log's own "session" fields say so (never logged twice).
    recoverAppendedLog(logPath);
    const std::set<std::string> inLog = loggedSessions();
    for (const auto& e : fs::directory_iterator(sessionsDir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() != 21 || name.compare(16, 5, ".json") != 0 || !validId(name.substr(0, 16))) continue;
      try {
        const json meta = json::parse(readFile(e.path().string()));
        auto s = std::make_unique<Session>();
        s->id = name.substr(0, 16);
        s->episode = meta.at("episode").get<std::string>();
        s->policy = meta.at("policy").get<std::string>();
        s->epsilon = meta.value("epsilon", o.epsilon);
        s->created = meta.value("created", std::string());
        const int ep = episodeIndex(s->episode);
        if (ep < 0) continue;  // the server runs on other tasks now
        s->episodeIndex = ep;
        recoverAppendedLog(journalPath(s->id));
        s->answers = readJournal(journalPath(s->id));
        s->logged = fs::exists(donePath(s->id), ec);
        if (!s->logged && inLog.count(s->id)) {
          writeFileAtomic(donePath(s->id), "logged\n");
          s->logged = true;
        }
        sessions[s->id] = std::move(s);
      } catch (const std::exception&) {
        continue;  // a half-written session file (never renamed into place) or a foreign one
      }
    }
  }

  // The sessions whose records the interaction log holds.
  std::set<std::string> loggedSessions() const {
    std::set<std::string> out;
    std::ifstream in(logPath);
    std::string line;
    while (std::getline(in, line)) {
      const json j = json::parse(line, nullptr, false);
      if (j.is_object() && j.contains("session") && j["session"].is_string()) out.insert(j["session"].get<std::string>());
    }
    return out;
  }

  // The journal's answers (its torn last line already cut off by recoverAppendedLog).
  static std::vector<Answer> readJournal(const std::string& path) {
    std::vector<Answer> out;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
      const json j = json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object()) break;
      Answer a;
      a.question = j.value("question", -1);
      a.label = j.value("label", 0);
      a.dontKnow = j.value("dont_know", false);
      a.seconds = j.value("seconds", -1.0);
      a.viewpoint = j.value("viewpoint", std::string());
      if (a.question != int(out.size())) break;
      out.push_back(a);
    }
    return out;
  }

  int episodeIndex(const std::string& instrId) const {
    for (size_t i = 0; i < tasks.episodes.size(); ++i) {
      if (tasks.episodes[i].instrId == instrId) return int(i);
    }
    return -1;
  }

  Session* find(const std::string& id) {
    std::lock_guard<std::mutex> lock(sessionsMutex);
    auto it = sessions.find(id);
    return it == sessions.end() ? nullptr : it->second.get();
  }

  // Starts the session's worker on first use (a restored session replays its journal).
  void ensureStarted(Session& s) {
    std::lock_guard<std::mutex> lock(s.m);
    if (s.phase != Phase::Idle) return;
    s.phase = Phase::Running;
    s.worker = std::thread([this, &s] { work(s); });
  }

  // Waits until the worker is not busy (a question is up, or the episode is over).
  static void waitSettled(Session& s, std::unique_lock<std::mutex>& lock) {
    s.cv.wait_for(lock, std::chrono::seconds(60), [&] { return s.phase != Phase::Running || s.closing; });
  }

  // ---- the worker: one episode ----

  void work(Session& s) {
    try {
      tasks::Trajectory traj;
      if (s.policy == "person") {
        traj = personEpisode(s);
      } else {
        const std::string file = s.policy == "asa" || o.baseAgent.empty() ? o.agent : o.baseAgent;
        auto loaded = train::loadCheckedAgent(file, world, "");
        train::EvalOptions eo;
        eo.policy = train::parsePolicy(s.policy);
        eo.epsilon = s.epsilon;
        eo.maxQuestions = o.maxQuestions;
        eo.maxActions = o.maxActions;
        eo.batchSize = 1;
        eo.answerer = [this, &s](const train::Question& q) { return ask(s, q); };
        const std::vector<agent::EnvEpisode> one = {tasks.episodes[size_t(s.episodeIndex)]};
        auto r = train::evaluateAgent(loaded.model, world.world, one, tasks.tasks, eo);
        traj = std::move(r.trajectories.at(0));
      }
      finish(s, traj);
    } catch (const Closing&) {
      std::lock_guard<std::mutex> lock(s.m);
      s.phase = Phase::Idle;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(s.m);
      s.phase = Phase::Failed;
      s.error = e.what();
    }
    s.cv.notify_all();
  }

  // A person as the agent: every step is a question, the answer is the move (0 = STOP).
  tasks::Trajectory personEpisode(Session& s) {
    const agent::EnvEpisode& e = tasks.episodes[size_t(s.episodeIndex)];
    const navgraph::NavGraph& g = world.world.graphs->at(e.scan);
    tasks::Trajectory traj;
    traj.instrId = e.instrId;
    int vp = e.start(), hi = train::nearestHeadingIndex(e.heading), ei = 1;
    traj.path.push_back({g.viewpoint(vp).id, e.heading, 0.0});
    for (int step = 0; step < o.maxActions; ++step) {
      const auto& cl = world.world.candidates->get(e.scan, vp, hi);
      train::Question q;
      q.number = step;
      q.scan = e.scan;
      q.vp = vp;
      q.headingIndex = hi;
      q.elevationIndex = ei;
      q.candidates = &cl;
      q.agentChoice = int(cl.size());
      q.trajectory = &traj;
      const int a = ask(s, q);
      traj.asks.push_back({int(traj.path.size()) - 1, g.viewpoint(vp).id,
                           a >= 0 && a < int(cl.size()) ? cl[size_t(a)].id() : g.viewpoint(vp).id});
      if (a < 0 || a >= int(cl.size())) break;
      const auto& c = cl[size_t(a)];
      vp = c.viewpoint->index;
      hi = c.viewIndex % navgraph::kHeadingCount;
      ei = c.viewIndex / navgraph::kHeadingCount;
      traj.path.push_back({c.id(), hi * kStep, (ei - 1) * kStep});
    }
    return traj;
  }

  // The answerer: a journalled answer (replay), else publish the question and wait.
  int ask(Session& s, const train::Question& q) {
    const int n = int(q.candidates->size());
    {
      std::lock_guard<std::mutex> lock(s.m);
      if (s.closing) throw Closing{};
      if (q.number < int(s.answers.size())) {
        const Answer& a = s.answers[size_t(q.number)];
        if (a.dontKnow) return train::kDontKnow;
        if (a.label < 0 || a.label > n) return train::kDontKnow;
        return a.label == 0 ? n : a.label - 1;
      }
    }
    Asked asked = describe(q);
    std::unique_lock<std::mutex> lock(s.m);
    s.asked = std::move(asked);
    s.phase = Phase::Asking;
    s.askedAt.reset();
    s.cv.notify_all();
    s.cv.wait(lock, [&] { return s.pending.has_value() || s.closing; });
    if (s.closing) throw Closing{};
    const int a = *s.pending;
    s.pending.reset();
    s.phase = Phase::Running;
    return a;
  }

  // The question as the page shows it, with its asking snapshot.
  Asked describe(const train::Question& q) {
    const navgraph::NavGraph& g = world.world.graphs->at(q.scan);
    const navgraph::Viewpoint& v = g.viewpoint(q.vp);
    Asked a;
    a.number = q.number;
    a.vp = q.vp;
    a.heading = q.headingIndex * kStep;
    a.elevation = (q.elevationIndex - 1) * kStep;
    for (const auto& p : q.trajectory->path) a.path.push_back(p.viewpoint);
    std::vector<renderer::SnapshotCandidate> marks;
    for (size_t k = 0; k < q.candidates->size(); ++k) {
      const auto& c = (*q.candidates)[k];
      double rel = c.absHeading - a.heading;
      rel = std::remainder(rel, 2 * kPi);
      a.candidates.push_back({int(k) + 1, c.id(), rel * 180 / kPi, c.distance});
      const navgraph::Viewpoint& cv = *c.viewpoint;
      marks.push_back({int(k) + 1, Eigen::Vector3d(cv.position.x(), cv.position.y(), cv.floorHeight()), cv.id});
    }
    renderer::RenderSettings rs;
    rs.width = o.viewWidth;
    rs.height = o.viewHeight;
    const renderer::CameraPose pose{v.position, a.heading, 0.0};
    std::lock_guard<std::mutex> lock(renderMutex);
    const auto img = renderer::makeSnapshot(*backend, sceneOf(g.scan()), pose, rs, marks, {}, &a.layout);
    a.jpeg = renderer::encodeImage(img, ".jpg", 88);
    return a;
  }

  // The mesh of a scan (under renderMutex).
  std::shared_ptr<const scene::Scene> sceneOf(const std::string& scan) {
    auto& sc = scenes[scan];
    if (!sc) sc = scene::loadScene(joinPath(o.dataset, "scans/" + scan + "/" + scan + ".glb"));
    return sc;
  }

  // The episode is over: its record appended to the interaction log (once), the summary.
  void finish(Session& s, const tasks::Trajectory& traj) {
    const agent::EnvEpisode& e = tasks.episodes[size_t(s.episodeIndex)];
    const navgraph::NavGraph& g = world.world.graphs->at(e.scan);
    const tasks::Evaluator ev(*world.world.graphs, tasks.tasks);
    const tasks::EpisodeScore score = ev.score(traj);
    std::vector<Answer> answers;
    {
      std::lock_guard<std::mutex> lock(s.m);
      answers = s.answers;
    }
    tasks::InteractionRecord rec;
    rec.instrId = e.instrId;
    rec.scan = g.scan();
    const auto* te = tasks.tasks.find(e.instrId);
    rec.instruction = te ? tasks.tasks.instruction(*te) : "";
    rec.policy = s.policy;
    rec.answeredBy = "person";
    rec.session = s.id;
    rec.states = traj.path;
    rec.reachedGoal = score.success;
    for (size_t k = 0; k < traj.asks.size(); ++k) {
      const auto& ask = traj.asks[k];
      tasks::InteractionQuestion q;
      q.step = ask.step;
      q.viewpoint = ask.viewpoint;
      q.heading = traj.path[size_t(ask.step)].heading;
      q.answer = ask.answer;
      if (k < answers.size()) {
        q.answerLabel = answers[k].dontKnow ? -1 : answers[k].label;
        q.answerSeconds = answers[k].seconds;
        q.dontKnow = answers[k].dontKnow;
      }
      rec.questions.push_back(std::move(q));
    }
    bool logged;
    {
      std::lock_guard<std::mutex> lock(s.m);
      logged = s.logged;
    }
    if (!logged) {
      {
        std::lock_guard<std::mutex> lock(logMutex);
        appendLineTo(logPath, tasks::interactionToJson(rec));
      }
      writeFileAtomic(donePath(s.id), "logged\n");
    }
    json summary = {{"success", score.success},
                    {"distance", score.navError},
                    {"length", score.length},
                    {"steps", score.steps},
                    {"questions", int(traj.asks.size())},
                    {"map", mapOf(g, e, traj)}};
    json qa = json::array();
    for (const auto& q : rec.questions) {
      json j = {{"step", q.step}, {"viewpoint", q.viewpoint}, {"answer", q.answer}, {"label", q.answerLabel},
                {"dont_know", q.dontKnow}};
      if (q.answerSeconds >= 0) j["seconds"] = q.answerSeconds;
      qa.push_back(std::move(j));
    }
    summary["qa"] = std::move(qa);
    std::lock_guard<std::mutex> lock(s.m);
    s.logged = true;
    s.summary = std::move(summary);
    s.finalVp = g.index(traj.path.back().viewpoint);
    s.phase = Phase::Finished;
  }

  // The top-down map: every included viewpoint (x, y), the edges, both paths as node indices.
  static json mapOf(const navgraph::NavGraph& g, const agent::EnvEpisode& e, const tasks::Trajectory& traj) {
    json nodes = json::array(), edges = json::array(), reference = json::array(), agentPath = json::array();
    for (int i = 0; i < g.size(); ++i) {
      const auto& v = g.viewpoint(i);
      nodes.push_back({{"id", v.id}, {"x", v.position.x()}, {"y", v.position.y()}, {"included", v.included}});
    }
    for (const auto& ed : g.edges()) edges.push_back({ed.a, ed.b});
    for (int p : e.path) reference.push_back(p);
    for (const auto& p : traj.path) agentPath.push_back(g.index(p.viewpoint));
    return {{"nodes", nodes}, {"edges", edges}, {"reference", reference}, {"agent", agentPath}};
  }

  // ---- the API ----

  json stateJson(Session& s) {
    // (s.m held by the caller)
    const agent::EnvEpisode& e = tasks.episodes[size_t(s.episodeIndex)];
    const auto* te = tasks.tasks.find(e.instrId);
    json j = {{"id", s.id},
              {"episode", s.episode},
              {"policy", s.policy},
              {"epsilon", s.epsilon},
              {"scan", world.world.graphs->at(e.scan).scan()},
              {"instruction", te ? tasks.tasks.instruction(*te) : ""},
              {"status", phaseName(s.phase)}};
    json answers = json::array();
    for (const auto& a : s.answers) answers.push_back(a.toJson());
    j["answers"] = std::move(answers);
    if (s.phase == Phase::Asking) {
      const Asked& a = s.asked;
      json cands = json::array();
      for (const auto& c : a.candidates) {
        cands.push_back({{"label", c.label}, {"viewpoint", c.viewpoint}, {"heading", c.heading}, {"distance", c.distance}});
      }
      json markers = json::array();
      for (const auto& m : a.layout.markers) {
        markers.push_back({{"label", m.label}, {"x", m.x}, {"y", m.y}, {"r", m.radius}, {"visible", m.visible}});
      }
      j["question"] = {{"number", a.number},
                       {"viewpoint", world.world.graphs->at(e.scan).viewpoint(a.vp).id},
                       {"heading", a.heading},
                       {"candidates", std::move(cands)},
                       {"path", a.path},
                       {"snapshot", "/api/sessions/" + s.id + "/snapshot/" + std::to_string(a.number) + ".jpg"},
                       {"panorama", "/api/sessions/" + s.id + "/panorama.jpg?at=" + std::to_string(a.number)},
                       {"width", a.layout.width},
                       {"height", a.layout.height},
                       {"strip_height", a.layout.stripHeight},
                       {"markers", std::move(markers)},
                       {"dont_know", s.policy != "person"}};
    }
    if (s.phase == Phase::Finished) {
      j["summary"] = s.summary;
      j["panorama"] = "/api/sessions/" + s.id + "/panorama.jpg?at=end";
    }
    if (s.phase == Phase::Failed) j["error"] = s.error;
    return j;
  }

  Reply stateOf(Session& s) {
    ensureStarted(s);
    std::unique_lock<std::mutex> lock(s.m);
    waitSettled(s, lock);
    return {200, stateJson(s)};
  }
};

SessionManager::SessionManager(const ServeOptions& options) : impl_(std::make_unique<Impl>(options)) {}
SessionManager::~SessionManager() = default;

void SessionManager::shutdown() { impl_->shutdown(); }

Reply SessionManager::episodes() const {
  json list = json::array();
  for (const auto& e : impl_->tasks.episodes) {
    const auto* te = impl_->tasks.tasks.find(e.instrId);
    list.push_back({{"id", e.instrId},
                    {"scan", impl_->world.world.graphs->at(e.scan).scan()},
                    {"instruction", te ? impl_->tasks.tasks.instruction(*te) : ""}});
  }
  return {200, json{{"episodes", std::move(list)}}};
}

Reply SessionManager::sessions() {
  json list = json::array();
  std::lock_guard<std::mutex> lock(impl_->sessionsMutex);
  for (auto& [id, s] : impl_->sessions) {
    std::lock_guard<std::mutex> sl(s->m);
    const char* status = s->phase == Phase::Idle ? (s->logged ? "finished" : "waiting") : phaseName(s->phase);
    list.push_back({{"id", id}, {"episode", s->episode}, {"policy", s->policy}, {"created", s->created},
                    {"answers", s->answers.size()}, {"status", status}});
  }
  return {200, json{{"sessions", std::move(list)}}};
}

Reply SessionManager::create(const std::string& body) {
  auto parsed = parseCreateRequest(body);
  if (auto* error = std::get_if<Reply>(&parsed)) return *error;
  const CreateRequest& req = std::get<CreateRequest>(parsed);
  const std::string& episode = req.episode;
  const int ep = impl_->episodeIndex(episode);
  if (ep < 0) return errorReply(404, "episode", "unknown episode '" + episode.substr(0, 80) + "'");
  const std::string& policy = req.policy;
  const double epsilon = req.epsilon.value_or(impl_->o.epsilon);
  auto s = std::make_unique<Session>();
  s->id = randomHex(16);
  s->episode = episode;
  s->episodeIndex = ep;
  s->policy = policy;
  s->epsilon = epsilon;
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  s->created = buf;
  const json meta = {{"id", s->id}, {"episode", episode}, {"policy", policy}, {"epsilon", epsilon}, {"created", s->created}};
  Session* raw = s.get();
  {
    std::lock_guard<std::mutex> lock(impl_->sessionsMutex);
    int open = 0;
    for (auto& [id, other] : impl_->sessions) {
      std::lock_guard<std::mutex> sl(other->m);
      open += !other->logged && other->phase != Phase::Finished && other->phase != Phase::Failed;
    }
    if (open >= impl_->o.maxOpenSessions) {
      return errorReply(429, "session", std::to_string(open) + " sessions are open (the limit, --max-sessions): finish one first");
    }
    writeFileAtomic(impl_->metaPath(raw->id), meta.dump() + "\n");
    impl_->sessions[s->id] = std::move(s);
  }
  Reply r = impl_->stateOf(*raw);
  r.status = 201;
  return r;
}

Reply SessionManager::state(const std::string& id) {
  Session* s = impl_->find(id);
  if (!s) return errorReply(404, "session", "unknown session '" + id.substr(0, 40) + "'");
  return impl_->stateOf(*s);
}

Reply SessionManager::answer(const std::string& id, const std::string& body) {
  Session* sp = impl_->find(id);
  if (!sp) return errorReply(404, "session", "unknown session '" + id.substr(0, 40) + "'");
  Session& s = *sp;
  auto parsed = parseAnswerRequest(body);
  if (auto* error = std::get_if<Reply>(&parsed)) return *error;
  const AnswerRequest& req = std::get<AnswerRequest>(parsed);
  const bool dontKnow = req.dontKnow;
  const double seconds = req.seconds;
  impl_->ensureStarted(s);
  std::unique_lock<std::mutex> lock(s.m);
  Impl::waitSettled(s, lock);
  const int number = req.question;
  if (s.phase != Phase::Asking) {
    return errorReply(409, "question", std::string("no question is waiting for an answer (the session is ") +
                                           phaseName(s.phase) + ")");
  }
  if (number != s.asked.number) {
    return errorReply(409, "question", "question " + std::to_string(number) + " was not asked (the question asked is " +
                                           std::to_string(s.asked.number) + ")");
  }
  if (dontKnow && s.policy == "person") return errorReply(422, "dont_know", "a person acting as the agent chooses a move or stops");
  const int n = int(s.asked.candidates.size());
  const int label = dontKnow ? 0 : req.label;
  if (label < 0 || label > n) {
    return errorReply(422, "label", "label " + std::to_string(label) + " is not a marker of question " +
                                        std::to_string(number) + " (0 to " + std::to_string(n) + ")");
  }
  Answer a;
  a.question = number;
  a.label = label;
  a.dontKnow = dontKnow;
  a.seconds = seconds >= 0 ? seconds : s.askedAt.seconds();
  a.viewpoint = impl_->world.world.graphs->at(impl_->tasks.episodes[size_t(s.episodeIndex)].scan).viewpoint(s.asked.vp).id;
  // On disk before the agent acts on it.
  try {
    appendLineTo(impl_->journalPath(s.id), a.toJson().dump());
  } catch (const std::exception& e) {
    return errorReply(500, "session", e.what());
  }
  s.answers.push_back(a);
  s.pending = dontKnow ? train::kDontKnow : (label == 0 ? n : label - 1);
  s.phase = Phase::Running;
  s.cv.notify_all();
  s.cv.wait_for(lock, std::chrono::seconds(60), [&] {
    return s.closing || s.phase == Phase::Finished || s.phase == Phase::Failed ||
           (s.phase == Phase::Asking && s.asked.number != number);
  });
  return {200, impl_->stateJson(s)};
}

bool SessionManager::snapshot(const std::string& id, int number, std::string& jpeg) {
  Session* s = impl_->find(id);
  if (!s) return false;
  std::lock_guard<std::mutex> lock(s->m);
  if (s->phase != Phase::Asking || s->asked.number != number) return false;
  jpeg = s->asked.jpeg;
  return true;
}

bool SessionManager::panorama(const std::string& id, std::string& jpeg) {
  Session* s = impl_->find(id);
  if (!s) return false;
  int vp = -1;
  {
    std::lock_guard<std::mutex> lock(s->m);
    if (s->phase == Phase::Asking) vp = s->asked.vp;
    if (s->phase == Phase::Finished) vp = s->finalVp;
  }
  if (vp < 0) return false;
  const auto& g = impl_->world.world.graphs->at(impl_->tasks.episodes[size_t(s->episodeIndex)].scan);
  const auto& v = g.viewpoint(vp);
  std::lock_guard<std::mutex> lock(impl_->renderMutex);
  impl_->backend->setScene(impl_->sceneOf(g.scan()));
  renderer::RenderSettings rs;
  const int w = impl_->o.panoramaWidth;
  const auto frame = renderer::renderEquirect(*impl_->backend, v.position, w, w / 2, rs);
  jpeg = renderer::encodeImage(frame.rgb, ".jpg", 85);
  return true;
}

}  // namespace justask::serve
