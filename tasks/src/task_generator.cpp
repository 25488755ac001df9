#include "justask/tasks/task_generator.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "justask/core/error.h"
#include "justask/navgraph/camera.h"
#include "justask/scene/mpcat40.h"
#include "justask/tasks/path_sampling.h"

namespace justask::tasks {

using scene::Scene;
using scene::SceneObject;
using scene::Vec3f;

namespace {

// Words for the objects an instruction may name (mpcat40 name -> phrases). Categories that
// are not here (walls, floors, doors, misc...) are never named.
const std::map<std::string, std::vector<std::string>>& objectWords() {
  static const std::map<std::string, std::vector<std::string>> words{
      {"bed", {"bed"}},
      {"sofa", {"couch", "sofa"}},
      {"table", {"table"}},
      {"chair", {"chair"}},
      {"fireplace", {"fireplace"}},
      {"tv_monitor", {"tv", "television"}},
      {"toilet", {"toilet"}},
      {"bathtub", {"bathtub", "tub"}},
      {"sink", {"sink"}},
      {"shower", {"shower"}},
      {"counter", {"counter"}},
      {"plant", {"plant"}},
      {"picture", {"picture", "painting"}},
      {"mirror", {"mirror"}},
      {"shelving", {"shelves", "bookshelf"}},
      {"cabinet", {"cabinet"}},
      {"chest_of_drawers", {"dresser"}},
      {"stool", {"stool"}},
      {"lighting", {"lamp"}},
      {"appliances", {"fridge", "refrigerator"}},
      {"seating", {"bench"}},
      {"gym_equipment", {"treadmill"}},
  };
  return words;
}

// Room types as an instruction names them.
std::string roomWord(const scene::Room& r) {
  switch (r.code) {
    case 't': return "bathroom";
    case 'j': return "laundry room";
    case 'e': return "entryway";
    case 's': return "stairs";
    default: return r.type.empty() ? "room" : r.type;
  }
}

double headingOf(const navgraph::Vec3& a, const navgraph::Vec3& b) { return std::atan2(b.x() - a.x(), b.y() - a.y()); }

template <typename T>
const T& pick(const std::vector<T>& v, std::mt19937_64& rng) {
  std::uniform_int_distribution<size_t> d(0, v.size() - 1);
  return v[d(rng)];
}

bool chance(double p, std::mt19937_64& rng) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; }

std::string turnPhrase(double turn, std::mt19937_64& rng) {
  const double deg = turn * 180.0 / navgraph::kPi;
  const bool right = deg > 0;
  const std::string side = right ? "right" : "left";
  const double a = std::abs(deg);
  if (a > 135) return pick<std::string>({"turn around", "turn around and go back"}, rng);
  if (a > 60) return pick<std::string>({"turn " + side, "make a " + side, "take a " + side, "go " + side}, rng);
  return pick<std::string>({"bear " + side, "veer " + side, "turn slightly " + side}, rng);
}

std::string capitalize(std::string s) {
  if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

// Joins clauses into sentences of one to three clauses.
std::string joinClauses(const std::vector<std::string>& clauses, std::mt19937_64& rng) {
  std::string out;
  size_t i = 0;
  while (i < clauses.size()) {
    const size_t take = std::min(clauses.size() - i, size_t(1 + std::uniform_int_distribution<int>(0, 1)(rng)));
    std::string sentence = clauses[i];
    for (size_t k = 1; k < take; ++k) {
      sentence += (k + 1 == take) ? pick<std::string>({" and ", ", then ", " and then "}, rng) : ", ";
      sentence += clauses[i + k];
    }
    if (!out.empty()) out += " ";
    out += capitalize(sentence) + ".";
    i += take;
  }
  return out;
}

// What a path passes, read off the scene.
struct PathFacts {
  std::vector<int> rooms;         // per viewpoint, -1 unknown
  std::vector<double> turns;      // per viewpoint: heading change there (index 0: from the start heading)
  std::vector<double> climbs;     // per edge: dz, metres
  std::vector<std::vector<int>> objects;  // per viewpoint: visible salient objects, nearest first
};

bool salient(const SceneObject& o) { return objectWords().count(o.categoryName) > 0; }

// Ranking of landmarks: distinctive furniture before generic wall decoration. Added to the
// distance, metres.
double saliencePenalty(const SceneObject& o) {
  static const std::set<std::string> mid{"chair", "plant", "mirror", "stool", "cabinet", "seating", "gym_equipment"};
  static const std::set<std::string> low{"picture", "lighting"};
  if (low.count(o.categoryName)) return 1.5;
  if (mid.count(o.categoryName)) return 0.5;
  return 0.0;
}

std::vector<int> visibleObjects(const Scene& scene, const scene::RayCaster& rays, const navgraph::Vec3& cam,
                                double radius) {
  std::vector<std::pair<double, int>> found;
  for (const auto& o : scene.objects) {
    if (!salient(o)) continue;
    const double dx = o.center.x() - cam.x(), dy = o.center.y() - cam.y(), dz = o.center.z() - cam.z();
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (d > radius || std::abs(dz) > 2.0 || d < 1e-3) continue;
    const Vec3f origin{float(cam.x()), float(cam.y()), float(cam.z())};
    const Vec3f dir{float(dx / d), float(dy / d), float(dz / d)};
    const scene::RayHit hit = rays.closestHit(origin, dir, 0.0f, float(d) + 0.05f);
    // Seen when the ray reaches the object itself, or nothing stands in front of its centre.
    const bool seen = !hit.hit || hit.semantics.instance == o.index || hit.distance >= float(d) - 0.05f;
    if (seen) found.emplace_back(d + saliencePenalty(o), o.index);
  }
  std::sort(found.begin(), found.end());
  std::vector<int> out;
  for (const auto& f : found) out.push_back(f.second);
  return out;
}

PathFacts readPath(const navgraph::NavGraph& g, const std::vector<int>& path, double startHeading, const Scene& scene,
                   const scene::RayCaster& rays, double radius) {
  PathFacts f;
  for (size_t i = 0; i < path.size(); ++i) {
    const navgraph::Viewpoint& v = g.viewpoint(path[i]);
    f.rooms.push_back(roomAt(scene, v.position.x(), v.position.y(), v.floorHeight()));
    f.objects.push_back(visibleObjects(scene, rays, v.position, radius));
  }
  double prev = startHeading;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const navgraph::Vec3& a = g.viewpoint(path[i]).position;
    const navgraph::Vec3& b = g.viewpoint(path[i + 1]).position;
    const double h = headingOf(a, b);
    f.turns.push_back(navgraph::wrapToPi(h - prev));
    f.climbs.push_back(b.z() - a.z());
    prev = h;
  }
  f.turns.push_back(0.0);
  return f;
}

std::string objectName(const SceneObject& o, std::mt19937_64& rng) { return pick(objectWords().at(o.categoryName), rng); }

// Style of an instruction: which details it keeps.
enum class Style { Detailed, Rooms, Landmarks };

struct Built {
  std::string text;
  std::vector<Mention> mentions;
};

Built describe(const PathFacts& f, const Scene& scene, Style style, std::mt19937_64& rng) {
  Built out;
  std::vector<std::string> clauses;
  const size_t n = f.rooms.size();
  auto room = [&](int r) {
    out.mentions.push_back({Mention::Room, r});
    return roomWord(scene.rooms[size_t(r)]);
  };
  auto object = [&](int o) {
    out.mentions.push_back({Mention::Object, o});
    return objectName(scene.objects[size_t(o)], rng);
  };
  // The goal landmark: the nearest salient object seen from the goal. It is kept for the
  // end, so it is never "passed" on the way.
  const int goalRoom = f.rooms.back();
  const int goalObject = f.objects.back().empty() ? -1 : f.objects.back().front();
  std::set<int> named;
  std::set<std::string> categories;  // one landmark per category and instruction
  if (goalObject >= 0) {
    named.insert(goalObject);
    categories.insert(scene.objects[size_t(goalObject)].categoryName);
  }
  int passed = 0;
  // Start: face the first edge.
  if (std::abs(f.turns[0]) > navgraph::kPi / 6 && style != Style::Landmarks) clauses.push_back(turnPhrase(f.turns[0], rng));
  bool stairsSaid = false;
  size_t lastTurn = size_t(-2);  // index of the last turn clause
  if (!clauses.empty()) lastTurn = 0;
  for (size_t i = 0; i + 1 < n; ++i) {
    const int here = f.rooms[i], next = f.rooms[i + 1];
    // A turn, unless the previous clause was one too ("take a right and go right").
    if (i > 0 && std::abs(f.turns[i]) > navgraph::kPi / 4 && style == Style::Detailed && lastTurn + 1 != clauses.size()) {
      clauses.push_back(turnPhrase(f.turns[i], rng));
      lastTurn = clauses.size() - 1;
    }
    if (std::abs(f.climbs[i]) > 0.5) {
      if (!stairsSaid) {
        clauses.push_back(f.climbs[i] > 0 ? pick<std::string>({"go up the stairs", "walk up the stairs", "climb the stairs"}, rng)
                                          : pick<std::string>({"go down the stairs", "walk down the stairs"}, rng));
        stairsSaid = true;
      }
      continue;
    }
    if (here != next && next >= 0 && scene.rooms[size_t(next)].code != 's') {
      if (here >= 0 && i == 0 && scene.rooms[size_t(here)].code != 's' && chance(0.6, rng)) {
        clauses.push_back(pick<std::string>({"exit the ", "walk out of the ", "leave the ", "go out of the ", "head out of the ", "step out of the "}, rng) + room(here));
      }
      // "Through" only for a room the path also leaves again.
      const bool leavesAgain = std::find(f.rooms.begin() + std::ptrdiff_t(i) + 2, f.rooms.end(), next) != f.rooms.end() &&
                               f.rooms.back() != next;
      if (leavesAgain && style != Style::Landmarks && chance(0.5, rng)) {
        const bool hall = scene.rooms[size_t(next)].code == 'h';
        clauses.push_back((hall ? pick<std::string>({"walk down the ", "go down the ", "continue down the "}, rng)
                                : pick<std::string>({"walk through the ", "go through the ", "cross the ", "continue through the "}, rng)) +
                          room(next));
      } else {
        clauses.push_back(pick<std::string>({"enter the ", "go into the ", "walk into the ", "head into the ", "step into the ", "make your way into the ", "continue into the "}, rng) + room(next));
      }
    } else if (style != Style::Rooms && i + 1 < n - 1 && passed < 2) {
      // A landmark passed on the way (not the one at the goal).
      for (int o : f.objects[i + 1]) {
        const std::string& cat = scene.objects[size_t(o)].categoryName;
        if (named.count(o) || categories.count(cat)) continue;
        named.insert(o);
        categories.insert(cat);
        ++passed;
        clauses.push_back(pick<std::string>({"walk past the ", "go past the ", "pass the ", "walk by the ", "continue past the ", "move past the "}, rng) + object(o));
        break;
      }
    } else if (style == Style::Detailed && here == next && clauses.empty()) {
      clauses.push_back(pick<std::string>({"walk straight", "go straight", "walk forward", "go forward", "walk ahead", "continue straight ahead", "move forward"}, rng));
    }
  }
  // The goal: its landmark, else the room.
  if (goalObject >= 0 && (style != Style::Rooms || chance(0.5, rng))) {
    clauses.push_back(pick<std::string>({"stop next to the ", "wait by the ", "stop in front of the ", "stop near the ", "wait beside the ", "stop when you reach the ", "wait once you get to the "}, rng) +
                      object(goalObject));
  } else if (goalRoom >= 0) {
    if (scene.rooms[size_t(goalRoom)].code == 's') {
      // A stairwell is not a room one stops "in": its top or bottom.
      double climb = 0;
      for (double c : f.climbs) climb += c;
      room(goalRoom);
      clauses.push_back(climb > 0.5    ? pick<std::string>({"stop at the top of the stairs", "wait at the top of the stairs"}, rng)
                        : climb < -0.5 ? pick<std::string>({"stop at the bottom of the stairs", "wait at the bottom of the stairs"}, rng)
                                       : pick<std::string>({"stop next to the stairs", "wait by the stairs"}, rng));
    } else {
      clauses.push_back(pick<std::string>({"stop in the ", "wait in the ", "stop once you are in the ", "wait once you reach the ", "stop inside the "}, rng) + room(goalRoom));
    }
  } else {
    clauses.push_back(pick<std::string>({"stop there", "wait there", "stop"}, rng));
  }
  if (clauses.size() == 1) clauses.insert(clauses.begin(), pick<std::string>({"walk forward", "go straight"}, rng));
  out.text = joinClauses(clauses, rng);
  return out;
}

Built vagueInstruction(const PathFacts& f, const Scene& scene, std::mt19937_64& rng) {
  Built out;
  // "Go into the bedroom" when the house has more than one room of the goal's type.
  const int goalRoom = f.rooms.back();
  if (goalRoom >= 0) {
    const std::string type = roomWord(scene.rooms[size_t(goalRoom)]);
    int same = 0;
    for (const auto& r : scene.rooms) same += roomWord(r) == type;
    if (same > 1) {
      out.mentions.push_back({Mention::Room, goalRoom});
      out.text = pick<std::string>({"Go into the ", "Walk to the ", "Head into the "}, rng) + type + " and stop.";
      return out;
    }
  }
  out.text = pick<std::string>({"Walk a bit and stop.", "Go forward a little and wait.", "Walk ahead and stop somewhere."}, rng);
  return out;
}

}  // namespace

int roomAt(const Scene& scene, double x, double y, double floorZ) {
  int best = -1;
  double bestArea = 1e30;
  for (const auto& r : scene.rooms) {
    if (floorZ < r.box.min.z() - 0.5 || floorZ > r.box.max.z() - 0.3) continue;
    bool inside = false;
    if (r.polygon.size() >= 3) {
      for (size_t i = 0, j = r.polygon.size() - 1; i < r.polygon.size(); j = i++) {
        const auto& a = r.polygon[i];
        const auto& b = r.polygon[j];
        if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) inside = !inside;
      }
    } else {
      inside = x >= r.box.min.x() && x <= r.box.max.x() && y >= r.box.min.y() && y <= r.box.max.y();
    }
    if (!inside) continue;
    // Nested regions (e.g. stairs inside a hall): the smallest wins.
    const double area = double(r.box.max.x() - r.box.min.x()) * double(r.box.max.y() - r.box.min.y());
    if (area < bestArea) {
      bestArea = area;
      best = r.index;
    }
  }
  return best;
}

std::vector<GeneratedTask> generateTasks(const navgraph::NavGraph& g, const Scene& scene, const scene::RayCaster& rays,
                                         const TaskGenOptions& o, int firstPathId) {
  if (o.minEdges < 1 || o.maxEdges < o.minEdges) throw InvalidArgument("task generation: bad edge limits");
  if (o.instructionsPerPath < 1) throw InvalidArgument("task generation: instructionsPerPath must be positive");
  for (size_t i = 0; i < scene.rooms.size(); ++i) {
    if (scene.rooms[i].index != int(i)) throw InvalidArgument("scene '" + scene.name + "': room indices must be 0..n-1");
  }
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.objects[i].index != int(i)) throw InvalidArgument("scene '" + scene.name + "': object indices must be 0..n-1");
  }
  std::mt19937_64 rng(o.seed);
  std::vector<int> starts;
  for (const auto& v : g.viewpoints()) {
    if (v.included) starts.push_back(v.index);
  }
  if (starts.empty()) throw InvalidArgument("scan '" + g.scan() + "' has no included viewpoints");
  std::vector<GeneratedTask> out;
  std::set<std::pair<int, int>> used;
  std::uniform_real_distribution<double> heading(0.0, 2 * navgraph::kPi);
  const PathLimits limits{o.minEdges, o.maxEdges, o.minLength, o.maxLength};
  for (int attempt = 0; int(out.size()) < o.paths && attempt < o.paths * 50; ++attempt) {
    const auto [s, t] = drawShortestPath(g, starts, limits, used, rng);
    if (s < 0) continue;
    used.insert({s, t});
    const std::vector<int> path = g.shortestPath(s, t);
    GeneratedTask gt;
    R2RTask& task = gt.task;
    task.pathId = std::to_string(firstPathId + int(out.size()));
    task.scan = g.scan();
    for (int v : path) task.path.push_back(g.viewpoint(v).id);
    task.heading = std::round(heading(rng) * 1000.0) / 1000.0;
    task.distance = std::round(g.distance(s, t) * 100.0) / 100.0;
    const PathFacts facts = readPath(g, path, task.heading, scene, rays, o.objectRadius);
    const Style styles[] = {Style::Detailed, Style::Rooms, Style::Landmarks};
    for (int k = 0; k < o.instructionsPerPath; ++k) {
      const bool vague = chance(o.vagueShare, rng);
      const Built b = vague ? vagueInstruction(facts, scene, rng) : describe(facts, scene, styles[k % 3], rng);
      task.instructions.push_back(b.text);
      gt.mentions.push_back(b.mentions);
      gt.vague.push_back(vague);
    }
    out.push_back(std::move(gt));
  }
  if (out.empty()) {
    throw InvalidArgument("scan '" + g.scan() + "': no path with " + std::to_string(o.minEdges) + " to " +
                          std::to_string(o.maxEdges) + " edges and " + std::to_string(o.minLength) + " to " +
                          std::to_string(o.maxLength) + " m");
  }
  return out;
}

}  // namespace justask::tasks
