// `justask navgraph build` (scene issue).
#include "commands.h"

namespace justask::app {

void addNavgraphBuildCommand(CLI::App& navgraph) { (void)navgraph; }

}  // namespace justask::app
