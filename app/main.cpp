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
#include "justask/core/ranks.h"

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

// "justask: error: ..." once: a collective error (every rank has it) on rank 0 only, any other
// with its rank when the job has several.
void printError(const char* kind, const std::string& what, bool collective) {
  const justask::RankInfo& r = justask::ranks();
  if (collective && r.rank != 0) return;
  std::cerr << "justask: " << kind;
  if (r.size > 1 && !collective) std::cerr << " (rank " << r.rank << " of " << r.size << ")";
  std::cerr << ": " << what << "\n";
}

int run(int argc, char** argv) {
  CLI::App app{"justask: an offline simulator and asking agents for vision-and-language navigation"};
  app.require_subcommand(1);
  addCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help exits 0
  } catch (const justask::RanksError& e) {
    printError("error", e.what(), true);
    return 1;
  } catch (const justask::Error& e) {
    printError("error", e.what(), false);
    return 1;
  } catch (const std::bad_alloc&) {
    printError("internal error", "out of memory", false);
    return 3;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    printError("internal error", what.substr(0, what.find('\n')), false);
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    // May re-execute this program once (blas_kernels.h): with the AVX-512 BLAS kernels, and for
    // the commands that run torch with its idle threads waiting passively.
    justask::selectThreadingAndBlas(argv, argc > 1 && justask::app::runsTorch(argv[1]));
    // One of several processes under mpirun / srun (core/ranks.h, docs/SCALING.md).
    justask::initRanks(&argc, &argv);
  } catch (const justask::Error& e) {
    std::cerr << "justask: error: " << e.what() << "\n";
    return 1;
  }
  const int rc = run(argc, argv);
  // A rank that failed alone leaves MPI to its launcher, which stops the others (they may wait
  // in a collective); the others finish MPI together.
  if (rc == 0 || justask::ranks().size == 1) justask::finalizeRanks();
  return rc;
}
