#pragma once
// The processes of one job (docs/SCALING.md): MPI's world when the program was started by a
// launcher (mpirun, srun), else this process alone. The sharded jobs (features,
// render-dataset) split their work by rank(); everything here is a no-op for one process, so
// the library behaves the same without MPI.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "justask/core/error.h"

namespace justask {

/// An error every rank of the job raises together (settings that disagree, a rank that failed):
/// the program prints it once.
class RanksError : public Error {
 public:
  explicit RanksError(const std::string& message) : Error(message) {}
};

struct RankInfo {
  int rank = 0;  ///< this process, 0..size-1
  int size = 1;  ///< processes in the job
};

/// This process's place in the job ({0, 1} until initRanks found a launcher).
const RankInfo& ranks();

/// Whether this build has MPI (find_package(MPI) at configure time).
bool mpiBuilt();

/// Called once by the program's main: MPI_Init when a launcher's environment says this
/// process is one of several (OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_SIZE, SLURM's PMI), else
/// nothing. A launcher's environment without MPI in the build throws Error.
void initRanks(int* argc, char*** argv);
/// MPI_Finalize when initRanks started MPI.
void finalizeRanks();

/// Waits for every rank. Collective.
void barrier();

/// This rank's equal share [first, second) of `n` items in order (all of them for one process).
std::pair<std::size_t, std::size_t> rankSlice(std::size_t n);

/// Rank 0's `mine` on every rank (a decision made by rank 0's clock, say). Collective.
bool rankZeroSays(bool mine);

/// Sums `n` values over the ranks, in place on every rank (float summation in MPI's order).
/// Collective.
void allReduceSum(float* data, std::size_t n);
void allReduceSum(double* data, std::size_t n);
/// Rank 0's `bytes` bytes at `data` to every rank. Collective.
void broadcastBytes(void* data, std::size_t bytes);

/// Every rank's `mine`, in rank order ({mine} for one process). Collective.
std::vector<std::string> allGather(const std::string& mine);

/// Collective: every rank passed the same `text` (a job's settings, one per line), or every
/// rank throws RanksError "<job>: rank R disagrees with rank 0 on its settings: '<line>'
/// against '<line>'" naming the first rank and line that differ, before any work.
void requireSameSettings(const std::string& job, const std::string& text);

/// Collective: each rank's outcome (null when it succeeded). One process: rethrows its own
/// failure unchanged. Several: when any rank failed, every rank throws RanksError "<job>: rank R
/// failed: <message>" naming each failed rank (one line each).
void agreeOnOutcome(const std::string& job, std::exception_ptr failure);

/// For its lifetime this rank works alone: ranks() is {0, 1} and the collectives are this
/// process's own (a job that spreads whole runs over the ranks runs each one rank-locally).
class LocalRanks {
 public:
  LocalRanks();
  ~LocalRanks();
  LocalRanks(const LocalRanks&) = delete;
  LocalRanks& operator=(const LocalRanks&) = delete;

 private:
  RankInfo saved_;
};

/// Runs jobs 0..count-1 over the ranks after requireSameSettings(job, settings). At least as
/// many jobs as ranks: job k on rank k mod N, each rank-locally (LocalRanks); the jobs' own
/// progress bars are silent and rank 0 draws one bar of the runs finished on all ranks (when
/// `progress`); then agrees on the outcome (agreeOnOutcome: a failing rank named). Fewer jobs
/// than ranks: each job by all ranks together, in turn (a data-parallel training run). One
/// process: every job in order, its bars as they are.
void spreadOverRanks(const std::string& job, const std::string& settings, std::size_t count,
                     const std::function<void(std::size_t)>& run, bool progress = true);

/// The progress of a sharded job as one count on rank 0: add() on every rank (a message to
/// rank 0 from the others), total() on rank 0 (its own and what the others reported so far).
/// It counts over the ranks of the job it was made in (also inside a LocalRanks scope).
class RankProgress {
 public:
  RankProgress();
  RankProgress(const RankProgress&) = delete;
  RankProgress& operator=(const RankProgress&) = delete;
  ~RankProgress();
  void add(std::int64_t n);
  /// Rank 0: what every rank has reported so far (messages received without waiting).
  std::int64_t total();
  /// Collective: rank 0 receives every message still in flight; afterwards total() is exact.
  void finish();

 private:
  RankInfo world_;
  std::int64_t own_ = 0, others_ = 0, sent_ = 0, received_ = 0;
  bool finished_ = false;
};

}  // namespace justask
