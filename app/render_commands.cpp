// placeholder: renderer issue
#include "commands.h"

namespace justask::app {

void addRenderCommands(CLI::App& app) { (void)app; }

}  // namespace justask::app
