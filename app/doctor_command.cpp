// `justask doctor`: which rendering backends work on this machine and why the others do not,
// the EGL devices, what `--backend auto` picks, and the BLAS kernels training runs on.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "commands.h"
#include "justask/core/blas_kernels.h"
#include "justask/core/ranks.h"
#include "justask/core/error.h"
#include "justask/renderer/renderer.h"

namespace justask::app {

namespace {

void runDoctor() {
  namespace r = justask::renderer;
  std::printf("rendering backends:\n");
  for (const r::BackendReport& b : r::probeBackends()) {
    std::printf("  %-7s %-8s %s\n", r::backendName(b.backend).c_str(), b.works ? "works" : "FAILS", b.detail.c_str());
  }
  std::printf("EGL devices:\n");
  try {
    const auto devices = r::listEglDevices();
    if (devices.empty()) std::printf("  none\n");
    for (const r::EglDeviceInfo& d : devices) {
      std::string kind = d.software ? "software (Mesa)" : "hardware";
      if (d.cudaDevice >= 0) kind += ", CUDA device " + std::to_string(d.cudaDevice);
      if (!d.drmFile.empty()) kind += ", " + d.drmFile;
      std::printf("  device %d  %-8s %s: %s\n", d.index, d.works ? "works" : "FAILS", kind.c_str(), d.detail.c_str());
    }
  } catch (const std::exception& e) {
    std::printf("  cannot enumerate: %s\n", e.what());
  }
  try {
    const auto chosen = r::createRenderer(r::BackendRequest{});
    std::printf("--backend auto picks: %s\n", chosen->description().c_str());
  } catch (const std::exception& e) {
    std::printf("--backend auto fails: %s\n", e.what());
  }
  const char* forced = std::getenv("OPENBLAS_CORETYPE");
  std::printf("BLAS kernels: %s%s\n", blasDescription().c_str(),
              forced != nullptr ? (std::string(" (OPENBLAS_CORETYPE=") + forced + ")").c_str() : "");
  const char* wait = std::getenv("OMP_WAIT_POLICY");
  std::printf("torch threads wait: %s\n", wait != nullptr ? (std::string("OMP_WAIT_POLICY=") + wait).c_str()
                                                           : "spinning (OMP_WAIT_POLICY unset)");
  const RankInfo& job = ranks();
  std::printf("MPI: %s\n", !mpiBuilt() ? "not built in (install libopenmpi-dev and rebuild to run jobs under mpirun)"
                           : job.size > 1 ? ("rank " + std::to_string(job.rank) + " of " + std::to_string(job.size)).c_str()
                                        : "built in; one process (start with mpirun / srun to share a job: docs/SCALING.md)");
}

}  // namespace

void addDoctorCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("doctor", "Which rendering backends (EGL, OSMesa, Embree) work here, and why not; the BLAS kernels");
  cmd->callback(runDoctor);
}

}  // namespace justask::app
