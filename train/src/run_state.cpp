#include "run_state.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include <ATen/CPUGeneratorImpl.h>

#include "justask/agent/model_io.h"
#include "justask/core/append_log.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"

namespace justask::train {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<const agent::EnvEpisode*> batchOf(const std::vector<agent::EnvEpisode>& eps, uint64_t seed, int iter,
                                              int batchSize, std::vector<size_t>& perm, int64_t& permEpoch) {
  const int64_t n = int64_t(eps.size());
  std::vector<const agent::EnvEpisode*> out;
  for (int b = 0; b < batchSize; ++b) {
    const int64_t k = int64_t(iter) * batchSize + b;
    const int64_t epoch = k / n;
    if (epoch != permEpoch) {
      perm.resize(size_t(n));
      std::iota(perm.begin(), perm.end(), size_t(0));
      std::mt19937_64 r(seed * 0x9E3779B97F4A7C15ull + uint64_t(epoch));
      std::shuffle(perm.begin(), perm.end(), r);
      permEpoch = epoch;
    }
    out.push_back(&eps[perm[size_t(k % n)]]);
  }
  return out;
}

std::string rngState(const std::mt19937_64& r) {
  std::ostringstream s;
  s << r;
  return s.str();
}

void setRngState(std::mt19937_64& r, const std::string& state) {
  std::istringstream s(state);
  s >> r;
}

void truncateLog(const std::string& path, int iteration, bool csv) {
  if (!fs::exists(path)) return;
  recoverAppendedLog(path);  // a torn last line from a kill, dropped with a message
  std::ifstream in(path);
  std::string line, kept;
  bool header = csv;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (header) {
      kept += line + "\n";
      header = false;
      continue;
    }
    int it = 0;
    if (csv) {
      it = std::atoi(line.c_str());
    } else {
      try {
        it = json::parse(line).value("iteration", 0);
      } catch (const json::exception&) {
        throw FormatError(path, "line after iteration " + std::to_string(iteration), "not a JSON record");
      }
    }
    if (it > iteration) break;
    kept += line + "\n";
  }
  writeFileAtomic(path, kept);
}

void writeCheckpoint(const std::string& path, const std::string& key, const torch::nn::Module& module,
                     const torch::optim::Optimizer& optim, const json& state) {
  torch::serialize::OutputArchive ar, mw, ow;
  module.save(mw);
  optim.save(ow);
  ar.write(key, mw);
  ar.write("optimizer", ow);
  ar.write("torch_rng", at::detail::getDefaultCPUGenerator().get_state(), true);
  agent::writeString(ar, "state", state.dump());
  agent::saveArchiveAtomic(ar, path);
}

namespace {

torch::serialize::InputArchive openCheckpoint(const std::string& path) {
  if (!fs::exists(path)) throw IoError("--resume: no checkpoint at " + path);
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(path);
  } catch (const c10::Error& e) {
    throw FormatError(path, "archive", std::string("unreadable checkpoint (") + e.what_without_backtrace() + ")");
  }
  return ar;
}

}  // namespace

json readCheckpointState(const std::string& path, const std::string& key) {
  auto ar = openCheckpoint(path);
  // A file of another kind (an agent file, a speaker's checkpoint for an agent's run) is named
  // as such before anything is built from it.
  torch::serialize::InputArchive weights;
  if (!ar.try_read(key, weights)) {
    throw FormatError(path, key, "not a checkpoint of this kind of run (no '" + key +
                                     "' weights; an agent or speaker file, or another run's checkpoint?)");
  }
  std::string state;
  try {
    state = agent::readString(ar, "state");
  } catch (const c10::Error&) {
    throw FormatError(path, "state", "not a training checkpoint (no training state)");
  }
  const json j = parseJson(state, path);
  if (!j.is_object()) throw FormatError(path, "state", "the training state is not a JSON object");
  return j;
}

void restoreCheckpoint(const std::string& path, const std::string& key, torch::nn::Module& module,
                       torch::optim::Optimizer& optim) {
  auto ar = openCheckpoint(path);
  try {
    torch::serialize::InputArchive mw, ow;
    ar.read(key, mw);
    module.load(mw);
    ar.read("optimizer", ow);
    optim.load(ow);
    torch::Tensor gen;
    ar.read("torch_rng", gen, true);
    auto generator = at::detail::getDefaultCPUGenerator();
    generator.set_state(gen);
  } catch (const c10::Error& e) {
    throw FormatError(path, "archive", std::string("unreadable checkpoint (") + e.what_without_backtrace() + ")");
  }
}

}  // namespace justask::train
