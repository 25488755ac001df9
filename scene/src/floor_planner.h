#pragma once
// The floor planner of the procedural houses: levels, rooms (floor_planner.cpp), doorways,
// the front door and windows (floor_planner_openings.cpp).

#include <random>
#include <vector>

#include "house_strips.h"
#include "justask/scene/procedural_house.h"

namespace justask::scene::house {

/// A wall that two rooms of a level share, where a doorway may go.
struct Adjacency {
  int a = -1, b = -1;
  bool alongX = true;
  float line = 0, s0 = 0, s1 = 0;  ///< shared wall segment (centre lines), m
  float weight = 0;
};

/// Decides a house's floor plan from its options: levels, rooms, doorways, windows, stairs.
class FloorPlanner {
 public:
  FloorPlanner(const HouseOptions& o, std::mt19937_64& rng) : opt_(o), rng_(rng) {}

  HousePlan run();

 private:
  static constexpr int kAttempts = 40;

  void validate() const;
  int addRoom(char code, int level, PlanRect r, int cellKind);
  float stripDepth(const std::vector<Module>& a, const std::vector<Module>& b);

  /// Lays a strip's modules along x from x0, y in [y0, y1]; the band is at y1 (south strip) or
  /// at y0 (north strip).
  void layStrip(std::vector<Module>& strip, int level, float x0, float y0, float y1, bool bandAtY1);

  // One floor: public wing [0, Wp] x [0, D], hallway band and strips at x in [Wp, W]. When the
  // private rooms do not split evenly into two strips, the kitchen (+ dining) module moves from
  // the wing into a strip, next to the wing; failing that, one strip with the hallway along the
  // exterior.
  bool layoutOneFloor(int rooms);

  // Two floors: identical footprints; the ground-floor band is the stair hall, the upper band
  // the hallway around the stairwell.
  bool layoutTwoFloors(int rooms);

  // -------------------------------------------------------------------------------------------
  // Doorways.

  std::vector<Adjacency> adjacencies() const;

  /// Preference of a doorway between two rooms (lower is better).
  float weight(int i, int j) const;

  float doorWidth(char a, char b);
  bool placeDoorways();

  /// Open leaves must stay inside their room and off the other doorways' clear zones and the
  /// other leaves: else the hinge moves to the other jamb, else the doorway has no leaf.
  void settleLeaves();

  void makeDoorway(const Adjacency& a);

  /// Twin bedrooms: their doorways to the band side by side at their shared wall, alike.
  void placeTwinDoorways();

  bool validRooms() const;

  // -------------------------------------------------------------------------------------------
  // Exterior openings.

  struct Edge {
    bool alongX;
    float line, s0, s1;
  };
  /// Exterior walls of a room: edges on the footprint boundary.
  std::vector<Edge> exteriorEdges(const PlanRoom& r) const;

  void placeFrontDoor();
  void placeWindows();

  const HouseOptions& opt_;
  std::mt19937_64& rng_;
  HousePlan plan_;
  std::vector<int> cell_;  ///< per room: 0 spans its strip, 1 front cell, 2 back cell
  bool relaxed_ = false;
};

}  // namespace justask::scene::house
