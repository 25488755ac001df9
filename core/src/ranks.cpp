#include "justask/core/ranks.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "justask/core/error.h"
#include "justask/core/progress.h"

#ifdef JUSTASK_HAVE_MPI
// The C API only (Open MPI and MPICH would pull in their deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace justask {

namespace {

RankInfo g_ranks;
bool g_started = false;  // initRanks called MPI_Init

bool launchedAsOneOfMany() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK", "MPI_LOCALNRANKS"}) {
    if (const char* v = std::getenv(var); v && *v) return true;
  }
  return false;
}

#ifdef JUSTASK_HAVE_MPI
constexpr int kProgressTag = 7301;
#endif

// The first line where a and b differ, for messages.
std::pair<std::string, std::string> firstDifference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (;;) {
    const bool ga = bool(std::getline(sa, la)), gb = bool(std::getline(sb, lb));
    if (!ga) la = "(nothing)";
    if (!gb) lb = "(nothing)";
    if (la != lb || (!ga && !gb)) return {la, lb};
  }
}

}  // namespace

const RankInfo& ranks() { return g_ranks; }

bool mpiBuilt() {
#ifdef JUSTASK_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void initRanks(int* argc, char*** argv) {
  if (g_started || !launchedAsOneOfMany()) return;
#ifdef JUSTASK_HAVE_MPI
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_ranks.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_ranks.size);
#else
  (void)argc;
  (void)argv;
  throw Error("started by an MPI launcher, but this justask was built without MPI (install libopenmpi-dev and rebuild)");
#endif
}

void finalizeRanks() {
#ifdef JUSTASK_HAVE_MPI
  if (g_started) MPI_Finalize();
#endif
  g_started = false;
  g_ranks = RankInfo{};
}

void barrier() {
#ifdef JUSTASK_HAVE_MPI
  if (g_ranks.size > 1) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

#ifdef JUSTASK_HAVE_MPI
namespace {
// MPI counts are ints: large buffers go in pieces.
constexpr std::size_t kPiece = std::size_t(1) << 28;
}  // namespace
#endif

#ifdef JUSTASK_HAVE_MPI
namespace {
template <typename T>
void sumOverRanks(T* data, std::size_t n, MPI_Datatype type) {
  if (g_ranks.size == 1) return;
  for (std::size_t at = 0; at < n; at += kPiece)
    MPI_Allreduce(MPI_IN_PLACE, data + at, int(std::min(kPiece, n - at)), type, MPI_SUM, MPI_COMM_WORLD);
}
}  // namespace
void allReduceSum(float* data, std::size_t n) { sumOverRanks(data, n, MPI_FLOAT); }
void allReduceSum(double* data, std::size_t n) { sumOverRanks(data, n, MPI_DOUBLE); }
#else
void allReduceSum(float*, std::size_t) {}
void allReduceSum(double*, std::size_t) {}
#endif

void broadcastBytes(void* data, std::size_t bytes) {
#ifdef JUSTASK_HAVE_MPI
  if (g_ranks.size == 1) return;
  auto* p = static_cast<char*>(data);
  for (std::size_t at = 0; at < bytes; at += kPiece)
    MPI_Bcast(p + at, int(std::min(kPiece, bytes - at)), MPI_CHAR, 0, MPI_COMM_WORLD);
#else
  (void)data;
  (void)bytes;
#endif
}

std::pair<std::size_t, std::size_t> rankSlice(std::size_t n) {
  return {n * std::size_t(g_ranks.rank) / std::size_t(g_ranks.size),
          n * std::size_t(g_ranks.rank + 1) / std::size_t(g_ranks.size)};
}

bool rankZeroSays(bool mine) {
  char flag = mine ? 1 : 0;
  broadcastBytes(&flag, 1);
  return flag != 0;
}

std::vector<std::string> allGather(const std::string& mine) {
  if (g_ranks.size == 1) return {mine};
#ifdef JUSTASK_HAVE_MPI
  // Any size (a rank's share of rendered views can pass MPI's int counts): the lengths first,
  // then each rank's bytes broadcast from it in pieces.
  const int n = g_ranks.size;
  unsigned long long len = mine.size();
  std::vector<unsigned long long> lens(static_cast<size_t>(n));
  MPI_Allgather(&len, 1, MPI_UNSIGNED_LONG_LONG, lens.data(), 1, MPI_UNSIGNED_LONG_LONG, MPI_COMM_WORLD);
  std::vector<std::string> out(static_cast<size_t>(n));
  for (int r = 0; r < n; ++r) {
    std::string& s = out[size_t(r)];
    if (r == g_ranks.rank) s = mine;
    else s.assign(size_t(lens[size_t(r)]), '\0');
    for (std::size_t at = 0; at < s.size(); at += kPiece)
      MPI_Bcast(s.data() + at, int(std::min(kPiece, s.size() - at)), MPI_CHAR, r, MPI_COMM_WORLD);
  }
  return out;
#else
  return {mine};
#endif
}

void requireSameSettings(const std::string& job, const std::string& text) {
  const std::vector<std::string> all = allGather(text);
  for (size_t r = 1; r < all.size(); ++r) {
    if (all[r] == all[0]) continue;
    const auto [here, there] = firstDifference(all[r], all[0]);
    throw RanksError(job + ": rank " + std::to_string(r) + " disagrees with rank 0 on its settings: '" + here +
                          "' against '" + there + "'");
  }
}

void agreeOnOutcome(const std::string& job, std::exception_ptr failure) {
  if (g_ranks.size == 1) {
    if (failure) std::rethrow_exception(failure);
    return;
  }
  std::string error;
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const std::exception& e) {
      error = e.what();
    } catch (...) {
      error = "an unknown exception";
    }
    if (error.empty()) error = "failed";
  }
  const std::vector<std::string> all = allGather(error);
  std::string msg;
  for (size_t r = 0; r < all.size(); ++r) {
    if (all[r].empty()) continue;
    if (!msg.empty()) msg += "\n";
    msg += job + ": rank " + std::to_string(r) + " failed: " + all[r];
  }
  if (!msg.empty()) throw RanksError(msg);
}

LocalRanks::LocalRanks() : saved_(g_ranks) { g_ranks = RankInfo{}; }
LocalRanks::~LocalRanks() { g_ranks = saved_; }

void spreadOverRanks(const std::string& job, const std::string& settings, std::size_t count,
                     const std::function<void(std::size_t)>& run, bool progress) {
  requireSameSettings(job, settings);
  const RankInfo me = g_ranks;
  std::exception_ptr failure;
  if (me.size == 1 || count < std::size_t(me.size)) {
    // One process: every run in order. Fewer runs than ranks: each run by all ranks together
    // (data-parallel), one after another; a failure is not caught here: the failing rank ends
    // the job (the others may be inside a collective of the run).
    for (std::size_t k = 0; k < count; ++k) run(k);
    return;
  }
  // One bar on rank 0 for the whole job: the runs finished on every rank, redrawn whenever a
  // run's own (silenced) bar moves on rank 0.
  RankProgress done;
  ProgressBar bar(job + ": " + std::to_string(count) + " runs over " + std::to_string(me.size) + " ranks", count,
                  progress && me.rank == 0);
  {
    QuietProgressBars quiet([&] {
      if (me.rank == 0) bar.update(std::size_t(done.total()));
    });
    try {
      for (std::size_t k = std::size_t(me.rank); k < count; k += std::size_t(me.size)) {
        {
          LocalRanks alone;
          run(k);
        }
        done.add(1);
        if (me.rank == 0) bar.update(std::size_t(done.total()));
      }
    } catch (...) {
      failure = std::current_exception();
    }
  }
  done.finish();
  bar.update(std::size_t(done.total()));
  if (!failure) bar.finish();
  agreeOnOutcome(job, failure);
}

RankProgress::RankProgress() : world_(g_ranks) {}
RankProgress::~RankProgress() = default;

void RankProgress::add(std::int64_t n) {
  own_ += n;
#ifdef JUSTASK_HAVE_MPI
  if (world_.size > 1 && world_.rank != 0) {
    long long v = n;
    MPI_Send(&v, 1, MPI_LONG_LONG, 0, kProgressTag, MPI_COMM_WORLD);
    ++sent_;
  }
#endif
}

std::int64_t RankProgress::total() {
#ifdef JUSTASK_HAVE_MPI
  if (world_.size > 1 && world_.rank == 0 && !finished_) {
    for (;;) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, kProgressTag, MPI_COMM_WORLD, &flag, &st);
      if (!flag) break;
      long long v = 0;
      MPI_Recv(&v, 1, MPI_LONG_LONG, st.MPI_SOURCE, kProgressTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      others_ += v;
      ++received_;
    }
  }
#endif
  return own_ + others_;
}

void RankProgress::finish() {
  if (finished_) return;
#ifdef JUSTASK_HAVE_MPI
  if (world_.size > 1) {
    long long sent = sent_, all = 0;
    MPI_Reduce(&sent, &all, 1, MPI_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
    if (world_.rank == 0) {
      (void)total();
      while (received_ < all) {
        long long v = 0;
        MPI_Recv(&v, 1, MPI_LONG_LONG, MPI_ANY_SOURCE, kProgressTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        others_ += v;
        ++received_;
      }
    }
  }
#endif
  finished_ = true;
}

}  // namespace justask
