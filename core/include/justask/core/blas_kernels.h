#pragma once
// OpenBLAS kernel selection for the process.
//
// OpenBLAS picks its kernel set when it is loaded, before main(): the one OPENBLAS_CORETYPE
// names, else the one for the CPU it detects. A kernel set older than the CPU (an environment
// forcing OPENBLAS_CORETYPE=Haswell on a machine with AVX-512, or an OpenBLAS that does not
// know the CPU) leaves much of the machine unused: on this project's AVX-512 machines sgemm runs
// about 1.5 times faster with the SkylakeX kernels (README, "Training speed"). justask therefore
// re-executes itself once with OPENBLAS_CORETYPE=SkylakeX when the CPU has AVX-512 (F, CD, BW,
// DQ, VL) and the running kernels do not use it. JUSTASK_BLAS=keep keeps OpenBLAS's choice.
//
// Thread pools: torch's threads (libgomp) and OpenBLAS's (pthreads) are two pools. libgomp's
// idle threads spin after each parallel region (OMP_WAIT_POLICY unset) and take the cores from
// OpenBLAS's threads: a 2048-d training iteration on two threads of the 2-core machine took
// 2.86 s with OMP_WAIT_POLICY=ACTIVE, against 1.11 s with PASSIVE and 1.76 s on one thread
// (README, "Training speed"). libgomp reads the variable when it is loaded, before main(), so commands
// that run torch re-execute once with it set where it is unset; a value the user set is kept.

#include <string>
#include <utility>
#include <vector>

namespace justask {

/// The kernel set OpenBLAS runs in this process ("Haswell", "SkylakeX", ...); empty when the
/// BLAS is not OpenBLAS.
std::string blasCoreName();

/// The threads of OpenBLAS's own pool (openblas_get_num_threads); 0 when the BLAS is not OpenBLAS.
int blasThreads();

/// Sets OpenBLAS's pool to n threads (n >= 1; no-op without OpenBLAS). torch::set_num_threads
/// does not reach it, so a "one thread" run would otherwise still spread its GEMMs over every
/// core (OPENBLAS_NUM_THREADS unset); agent::setComputeThreads sets both.
void setBlasThreads(int n);

/// "OpenBLAS <kernel set>", or "not OpenBLAS".
std::string blasDescription();

/// Whether an OpenBLAS kernel set (a blasCoreName()) uses AVX-512: SkylakeX, Cooperlake,
/// SapphireRapids (x86-64, OpenBLAS 0.3.21).
bool blasCoreUsesAvx512(const std::string& core);

/// Whether the CPU has the AVX-512 subsets OpenBLAS's SkylakeX kernels use (F, CD, BW, DQ, VL).
bool cpuHasAvx512();

/// The kernel set this process should switch to, or empty: "SkylakeX" when the CPU has AVX-512
/// but the running OpenBLAS kernels do not use it, unless JUSTASK_BLAS is "keep" ("auto", or
/// unset, lets justask choose; any other value throws InvalidArgument naming it).
std::string preferredBlasCore();

/// The environment variables this process should re-execute with, in order: OPENBLAS_CORETYPE
/// = preferredBlasCore() and JUSTASK_BLAS=keep (so that it happens once) when that is not
/// empty, and, for a command that runs torch (`runsTorch`), OMP_WAIT_POLICY=PASSIVE when
/// OMP_WAIT_POLICY is unset. Empty when nothing is to change.
std::vector<std::pair<std::string, std::string>> preferredEnvironment(bool runsTorch);

/// When preferredEnvironment(runsTorch) is not empty: sets it and re-executes this program
/// (/proc/self/exe) with the same arguments. Returns, the environment as it was, otherwise or
/// when the re-execution fails.
void selectThreadingAndBlas(char** argv, bool runsTorch);

}  // namespace justask
