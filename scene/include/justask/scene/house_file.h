#pragma once
// Matterport3D `.house` files (house_segmentations/<scan>.house): levels, regions (rooms),
// categories and objects. ASCII, one record per line, first token the record type; the
// first line is `ASCII 1.1`. Records read (extra trailing tokens are ignored):
//   L level_index #regions label  px py pz  xlo ylo zlo xhi yhi zhi ...
//   R region_index level_index 0 0 label  px py pz  xlo ylo zlo xhi yhi zhi  height ...
//   C category_index category_mapping_index category_mapping_name mpcat40_index mpcat40_name ...
//   O object_index region_index category_index  px py pz  a0x a0y a0z  a1x a1y a1z  r0 r1 r2 ...
//   S surface_index region_index 0 label ...      (a region's floor surface)
//   V vertex_index surface_index label px py pz ...  (the outline of a surface, in order)
// A room's polygon is the (x, y) outline of its region's first surface with 3 or more V
// records, made counter-clockwise; empty when there is none. H, P, I and E records are
// accepted and skipped. Levels, regions and objects must be
// numbered 0, 1, 2, ... in file order (as Matterport writes them), so that a record's index
// is its position in Scene::levels / rooms / objects. Names in C records write spaces as '#'.
// Frame: the file's own, z-up metres (the same as the Matterport meshes and connectivity).

#include <string>
#include <vector>

#include "justask/scene/scene.h"

namespace justask::scene {

/// One `C` record: a category used in the house and its mpcat40 class.
struct HouseCategory {
  int index = 0;            ///< category_index (what `O` records refer to)
  int mappingIndex = 0;     ///< row of Matterport's category_mapping.tsv (the PLY faces' category_id)
  std::string mappingName;  ///< raw category name, '#' read as ' '
  int mpcat40 = 0;          ///< mpcat40 index, 0..41
  std::string mpcat40Name;  ///< mpcat40 name, as in the mpcat40 table
};

/// The records of a .house file that justask uses.
struct HouseFile {
  std::vector<Level> levels;         ///< floorZ = zlo, ceilingZ = zhi of the L box
  std::vector<Room> rooms;           ///< regions; box = the R box, polygon from S / V records
  std::vector<SceneObject> objects;  ///< category = mpcat40 index through the C record
  std::vector<HouseCategory> categories;

  /// mpcat40 index of a category_mapping index (a PLY face's raw category_id): 0 (void) for
  /// ids <= 0, 41 (unlabeled) for a positive id that no C record of this house names.
  int mpcat40OfMappingIndex(int mappingIndex) const;
};

/// Parses a .house file. Throws IoError when it cannot be read and FormatError naming the
/// file and the line for a malformed record.
HouseFile parseHouseFile(const std::string& path);

/// Replaces `scene.levels`, `scene.rooms` and `scene.objects` with the records of a .house
/// file (see parseHouseFile for the errors).
void readHouseFile(const std::string& path, Scene& scene);

}  // namespace justask::scene
