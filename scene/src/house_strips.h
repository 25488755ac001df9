#pragma once
// The rooms of a procedural house and the strips they are laid out in: which rooms a floor
// gets, the modules they form (a room spanning the strip, kitchen + dining, a column of two
// small cells, ...), how the modules split between the two strips and stretch to one length.

#include <cstdint>
#include <random>
#include <vector>

namespace justask::scene::house {

/// One slice of a strip module: a room spanning the strip's depth, or a column of two cells.
struct Slice {
  char front = 0;     ///< the room touching the band (or the only room)
  char back = 0;      ///< 0: `front` spans the depth; else the cell on the exterior side
  float lo = 0, nom = 0, hi = 0;  ///< width along the strip, m
  float width = 0;                ///< after stretching, m
  float backLo = 0, backHi = 0;   ///< depth of the back cell, m
  int hostSide = 0;   ///< -1 / +1: the cells belong to the previous / next slice's room
  bool twin = false;
};
using Module = std::vector<Slice>;

/// Width range (along the strip) of a room by its code, metres.
Slice sliceFor(char code, std::mt19937_64& rng);

struct StripSums {
  float lo = 0, nom = 0, hi = 0;
};
StripSums sums(const std::vector<Module>& strip);
/// Sets every slice's width so that the strip is `length` long (proportional to the room each
/// slice has to grow or shrink within [lo, hi]; beyond that, proportionally).
void stretch(std::vector<Module>& strip, float length);

/// Modules of a strip's rooms (codes in draw order).
std::vector<Module> makeModules(const std::vector<char>& codes, std::mt19937_64& rng, double twinShare);

/// One way to split modules between the two strips (bit m of `mask` set = module m goes north)
/// and the strip lengths it allows.
struct Split {
  uint32_t mask = 0;
  float lo = 0, hi = 0, nom = 0;  ///< common length range and the longer nominal length, m
  float imbalance = 0;            ///< difference of the nominal lengths, m
};

/// Every split with both strips non-empty whose length ranges overlap (`relaxed`: any length
/// above 0.8 x the shortest), most even first.
std::vector<Split> splits(const std::vector<Module>& mods, bool relaxed);
void split(const std::vector<Module>& mods, uint32_t mask, std::vector<Module>& south, std::vector<Module>& north);
bool contains(const std::vector<Module>& strip, char code);

// Room lists.

/// Private rooms (bedrooms and their satellites) of a one-floor house or an upper floor.
std::vector<char> privateRooms(int count, std::mt19937_64& rng, bool upper);
/// Ground-floor rooms of a two-floor house besides the stairs region.
std::vector<char> groundRooms(int count, std::mt19937_64& rng);

}  // namespace justask::scene::house
