// placeholder: renderer issue
#include "commands.h"

namespace justask::app {

void addDoctorCommand(CLI::App& app) { (void)app; }

}  // namespace justask::app
