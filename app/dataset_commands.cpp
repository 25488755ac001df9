// `justask tasks generate` and `justask dataset generate` (scene issue).
#include "commands.h"

namespace justask::app {

void addTasksCommand(CLI::App& app) { (void)app; }
void addDatasetCommand(CLI::App& app) { (void)app; }

}  // namespace justask::app
