#include "justask/bench/serve_bench.h"

#include <httplib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "justask/core/error.h"
#include "justask/core/timer.h"

namespace justask::bench {

namespace {

using nlohmann::json;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, size_t(std::ceil(p * double(v.size()))) - (p > 0 ? 1 : 0));
  return v[k];
}

json call(httplib::Client& cli, const std::string& method, const std::string& path, const json& body, int want) {
  auto res = method == "GET" ? cli.Get(path.c_str()) : cli.Post(path.c_str(), body.dump(), "application/json");
  if (!res) throw Error("bench serve: no reply to " + method + " " + path);
  if (res->status != want) throw Error("bench serve: " + method + " " + path + " -> " + std::to_string(res->status) + " " + res->body);
  return json::parse(res->body);
}

// Fetches the snapshot of the question in `state` (if one is asked); its size in bytes.
size_t fetchSnapshot(httplib::Client& cli, const json& state) {
  if (state.value("status", "") != "asking") return 0;
  auto res = cli.Get(state["question"]["snapshot"].get<std::string>().c_str());
  if (!res || res->status != 200) throw Error("bench serve: no snapshot");
  return res->body.size();
}

}  // namespace

BenchReport runServeBench(const ServeBenchOptions& options) {
  namespace fs = std::filesystem;
  serve::ServeOptions so = options.serve;
  so.host = "127.0.0.1";
  so.port = 0;
  so.state = (fs::temp_directory_path() / ("justask_bench_serve_" + std::to_string(::getpid()))).string();
  fs::remove_all(so.state);
  serve::Server server(so);
  const int port = server.start();
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(120, 0);
  cli.set_default_headers({{"Authorization", "Bearer " + server.token()}});
  const json episodes = call(cli, "GET", "/api/episodes", json(), 200)["episodes"];
  std::mt19937_64 rng(options.seed);
  std::vector<double> answerMs, firstMs;
  size_t bytes = 0;
  int sessions = 0;
  for (size_t e = 0; int(answerMs.size()) < options.answers && e < episodes.size(); ++e) {
    Stopwatch first;
    json state = call(cli, "POST", "/api/sessions",
                      {{"episode", episodes[e]["id"]}, {"policy", options.policy}, {"epsilon", options.epsilon}}, 201);
    bytes += fetchSnapshot(cli, state);
    firstMs.push_back(first.seconds() * 1000);
    ++sessions;
    const std::string id = state["id"];
    for (int k = 0; state.value("status", "") == "asking" && int(answerMs.size()) < options.answers; ++k) {
      const auto& q = state["question"];
      const int n = int(q["candidates"].size());
      const int label = k + 1 >= options.stopAfter || n == 0 ? 0 : 1 + int(rng() % uint64_t(n));
      Stopwatch clock;
      state = call(cli, "POST", "/api/sessions/" + id + "/answer",
                   {{"question", q["number"]}, {"label", label}, {"seconds", 0.5}}, 200);
      bytes += fetchSnapshot(cli, state);
      if (state.value("status", "") == "asking") answerMs.push_back(clock.seconds() * 1000);
    }
  }
  server.stop();
  fs::remove_all(so.state);
  if (answerMs.empty()) throw Error("bench serve: no question was answered (does the policy ask?)");
  BenchReport r("serve");
  r.setting("dataset", so.dataset);
  r.setting("agent", so.agent);
  r.setting("policy", options.policy);
  r.setting("view", std::to_string(so.viewWidth) + "x" + std::to_string(so.viewHeight));
  r.setting("sessions", std::to_string(sessions));
  const std::string how = "POST answer -> reply + GET next snapshot JPEG, " + std::to_string(answerMs.size()) + " answers";
  r.add("answer -> next snapshot p50", percentile(answerMs, 0.5), "ms", how);
  r.add("answer -> next snapshot p95", percentile(answerMs, 0.95), "ms", how);
  r.add("answer -> next snapshot max", percentile(answerMs, 1.0), "ms", how);
  r.add("new session -> first snapshot p50", percentile(firstMs, 0.5), "ms", "POST session + GET snapshot");
  r.add("snapshot size", double(bytes) / double(answerMs.size() + firstMs.size()) / 1024.0, "KiB", "mean JPEG");
  return r;
}

}  // namespace justask::bench
