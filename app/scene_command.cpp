// `justask scene ...` (scene issue).
#include "commands.h"

namespace justask::app {

void addSceneCommand(CLI::App& app) { (void)app; }

}  // namespace justask::app
