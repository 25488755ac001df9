#pragma once
// The Matterport3D label spaces: the 40 mpcat40 object categories (plus void and
// unlabeled) with display colours, and the region (room) label codes of .house files.

#include <array>
#include <cstdint>
#include <string>

namespace justask::scene {

struct Mpcat40Category {
  int index;
  const char* name;
  std::array<uint8_t, 3> color;  ///< display colour, RGB
};

constexpr int kMpcat40Count = 42;  ///< 0 void ... 40 misc, 41 unlabeled
/// The mpcat40 table, indexed by mpcat40 index.
const std::array<Mpcat40Category, kMpcat40Count>& mpcat40();
/// Index of an mpcat40 name (e.g. "chair"), or -1.
int mpcat40Index(const std::string& name);

/// Readable room type of a Matterport region code ('b' -> "bedroom"); "" if unknown.
std::string regionTypeName(char code);
/// Region code of a readable type ("bedroom" -> 'b'); '-' if unknown.
char regionCode(const std::string& type);

}  // namespace justask::scene
