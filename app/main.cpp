// justask: the command line. Each subcommand's handler throws justask::Error on bad input;
// it is printed here as one line. Exit status: 0 done, 1 bad input (a file, a key, a value:
// justask::Error), 2 bad usage (an unknown or missing flag), 3 an internal error (out of
// memory, a library's exception: its first line only, never a backtrace).

#include <iostream>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "justask/core/blas_kernels.h"
#include "justask/core/error.h"

namespace {

void addCommands(CLI::App& app) {
  justask::app::addSimCommand(app);
  justask::app::addEvalCommand(app);
  justask::app::addBaselineCommand(app);
  justask::app::addVocabCommand(app);
  justask::app::addSceneCommand(app);
  justask::app::addNavgraphCommand(app);
  justask::app::addTasksCommand(app);
  justask::app::addDatasetCommand(app);
  justask::app::addRenderCommands(app);
  justask::app::addDoctorCommand(app);
  justask::app::addFeaturesCommand(app);
  justask::app::addCnnCommand(app);
  justask::app::addBenchCommand(app);
  justask::app::addAgentCommand(app);
  justask::app::addExperimentCommand(app);
  justask::app::addSpeakerCommand(app);
  justask::app::addReportCommand(app);
  justask::app::addServeCommand(app);
  justask::app::addDemoCommand(app);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    // May re-execute this program once (blas_kernels.h): with the AVX-512 BLAS kernels, and for
    // the commands that run torch with its idle threads waiting passively.
    justask::selectThreadingAndBlas(argv, argc > 1 && justask::app::runsTorch(argv[1]));
  } catch (const justask::Error& e) {
    std::cerr << "justask: error: " << e.what() << "\n";
    return 1;
  }
  CLI::App app{"justask: an offline simulator and asking agents for vision-and-language navigation"};
  app.require_subcommand(1);
  addCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help exits 0
  } catch (const justask::Error& e) {
    std::cerr << "justask: error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "justask: internal error: out of memory\n";
    return 3;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    std::cerr << "justask: internal error: " << what.substr(0, what.find('\n')) << "\n";
    return 3;
  }
  return 0;
}
