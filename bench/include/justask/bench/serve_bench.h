#pragma once
// `justask bench serve`: the web app's latency through its HTTP API (serve/server.h): a server
// on a free port of 127.0.0.1 with a fresh state folder, sessions on the first episodes, every
// question answered at once; the figure is the time from sending an answer to having the next
// question's asking snapshot (the answer's reply plus the snapshot JPEG), which is what a person
// waits for.

#include <string>

#include "justask/core/bench_table.h"
#include "justask/serve/server.h"

namespace justask::bench {

struct ServeBenchOptions {
  serve::ServeOptions serve;  ///< dataset, agent, features...; host, port and state are set here
  std::string policy = "mc";  ///< asa, mc, base or person
  double epsilon = 1.0;       ///< MC: 1 asks at every step
  int answers = 60;           ///< answers measured in all (over as many episodes as needed)
  int stopAfter = 8;          ///< answers per episode before "stop here"
  uint64_t seed = 1;          ///< which markers are clicked
};

/// Runs the benchmark: p50 / p95 / max of answer -> next snapshot, and the first snapshot of a
/// new session.
BenchReport runServeBench(const ServeBenchOptions& options);

}  // namespace justask::bench
