#pragma once
// Scripted simulator runs (`justask sim`): JSON lines in, one JSON line per state out.
//
// Input line: {"mode":"discrete"|"continuous","scan":S,"viewpoint":V,"heading":H,
//              "elevation":E,"actions":[{"index":I,"heading":dH,"elevation":dE},...]}
// Output line per state (after newEpisode and after each action): {"scan","viewpoint",
// "heading","elevation","viewIndex","step","navigable":[{"id","rel_heading",
// "rel_elevation","rel_distance"},...]} with navigable[0] the current viewpoint.

#include <istream>
#include <memory>
#include <ostream>
#include <string>

#include "justask/navgraph/camera.h"
#include "justask/navgraph/nav_graph.h"

namespace justask::navgraph {

/// Runs every episode of `script`; `source` names it in errors. Blank lines are skipped.
/// Throws FormatError "<source>:<line>: ..." on a malformed line, an unknown scan or
/// viewpoint, or a bad action index; states printed before the error stay printed.
/// Returns the number of states printed.
size_t runSimScript(std::shared_ptr<const NavGraphSet> graphs, std::istream& script,
                    const std::string& source, std::ostream& out, const CameraConfig& camera);

}  // namespace justask::navgraph
