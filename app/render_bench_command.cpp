// placeholder: renderer issue
#include "commands.h"

namespace justask::app {

void addRenderBenchCommand(CLI::App& app) { (void)app; }

}  // namespace justask::app
