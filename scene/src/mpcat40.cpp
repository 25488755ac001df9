#include "justask/scene/mpcat40.h"

#include <cstring>

namespace justask::scene {

const std::array<Mpcat40Category, kMpcat40Count>& mpcat40() {
  // Index, name and display colour of the Matterport3D mpcat40 categories.
  static const std::array<Mpcat40Category, kMpcat40Count> table{{
      {0, "void", {0xff, 0xff, 0xff}},
      {1, "wall", {0xae, 0xc7, 0xe8}},
      {2, "floor", {0x70, 0x80, 0x90}},
      {3, "chair", {0x98, 0xdf, 0x8a}},
      {4, "door", {0xc5, 0xb0, 0xd5}},
      {5, "table", {0xff, 0x7f, 0x0e}},
      {6, "picture", {0xd6, 0x27, 0x28}},
      {7, "cabinet", {0x1f, 0x77, 0xb4}},
      {8, "cushion", {0xbc, 0xbd, 0x22}},
      {9, "window", {0xff, 0x98, 0x96}},
      {10, "sofa", {0x2c, 0xa0, 0x2c}},
      {11, "bed", {0xe3, 0x77, 0xc2}},
      {12, "curtain", {0xde, 0x9e, 0xd6}},
      {13, "chest_of_drawers", {0x94, 0x67, 0xbd}},
      {14, "plant", {0x8c, 0xa2, 0x52}},
      {15, "sink", {0x84, 0x3c, 0x39}},
      {16, "stairs", {0x9e, 0xda, 0xe5}},
      {17, "ceiling", {0x9c, 0x9e, 0xde}},
      {18, "toilet", {0xe7, 0x96, 0x9c}},
      {19, "stool", {0x63, 0x79, 0x39}},
      {20, "towel", {0x8c, 0x56, 0x4b}},
      {21, "mirror", {0xdb, 0xdb, 0x8d}},
      {22, "tv_monitor", {0xd6, 0x61, 0x6b}},
      {23, "shower", {0xce, 0xdb, 0x9c}},
      {24, "column", {0xe7, 0xba, 0x52}},
      {25, "bathtub", {0x39, 0x3b, 0x79}},
      {26, "counter", {0xa5, 0x51, 0x94}},
      {27, "fireplace", {0xad, 0x49, 0x4a}},
      {28, "lighting", {0xb5, 0xcf, 0x6b}},
      {29, "beam", {0x52, 0x54, 0xa3}},
      {30, "railing", {0xbd, 0x9e, 0x39}},
      {31, "shelving", {0xc4, 0x9c, 0x94}},
      {32, "blinds", {0xf7, 0xb6, 0xd2}},
      {33, "gym_equipment", {0x6b, 0x6e, 0xcf}},
      {34, "seating", {0xff, 0xbb, 0x78}},
      {35, "board_panel", {0xc7, 0xc7, 0xc7}},
      {36, "furniture", {0x8c, 0x6d, 0x31}},
      {37, "appliances", {0xe7, 0xcb, 0x94}},
      {38, "clothes", {0xce, 0x6d, 0xbd}},
      {39, "objects", {0x17, 0xbe, 0xcf}},
      {40, "misc", {0x7f, 0x7f, 0x7f}},
      {41, "unlabeled", {0x00, 0x00, 0x00}},
  }};
  return table;
}

int mpcat40Index(const std::string& name) {
  for (const auto& c : mpcat40()) {
    if (name == c.name) return c.index;
  }
  return -1;
}

namespace {
struct RegionName {
  char code;
  const char* name;
};
// Matterport .house region label codes.
constexpr RegionName kRegions[] = {
    {'a', "bathroom"},      {'b', "bedroom"},     {'c', "closet"},       {'d', "dining room"},
    {'e', "entryway"},      {'f', "family room"}, {'g', "garage"},       {'h', "hallway"},
    {'i', "library"},       {'j', "laundry room"}, {'k', "kitchen"},     {'l', "living room"},
    {'m', "meeting room"},  {'n', "lounge"},      {'o', "office"},       {'p', "porch"},
    {'r', "game room"},     {'s', "stairs"},      {'t', "toilet"},       {'u', "utility room"},
    {'v', "tv room"},       {'w', "gym"},         {'x', "outdoor"},      {'y', "balcony"},
    {'z', "other room"},    {'B', "bar"},         {'C', "classroom"},    {'D', "dining booth"},
    {'S', "spa"},           {'Z', "junk"},        {'-', "no label"},
};
}  // namespace

std::string regionTypeName(char code) {
  for (const auto& r : kRegions) {
    if (r.code == code) return r.name;
  }
  return "";
}

char regionCode(const std::string& type) {
  for (const auto& r : kRegions) {
    if (type == r.name) return r.code;
  }
  return '-';
}

}  // namespace justask::scene
