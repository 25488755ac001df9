#pragma once
// Run-folder helpers shared by the agent and speaker trainers (not a public header): batches
// that a resumed run picks again, RNG state as text, and log truncation on resume.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "justask/agent/nav_env.h"

namespace justask::train {

/// The episodes of iteration `iter`: the training set in a fresh permutation per epoch
/// (derived from the seed and the epoch, so a resumed run picks the same batches). `perm`
/// and `permEpoch` cache the current epoch's permutation between calls.
std::vector<const agent::EnvEpisode*> batchOf(const std::vector<agent::EnvEpisode>& eps, uint64_t seed, int iter,
                                              int batchSize, std::vector<size_t>& perm, int64_t& permEpoch);

std::string rngState(const std::mt19937_64& r);
void setRngState(std::mt19937_64& r, const std::string& state);

/// Keeps the log lines whose iteration is <= `iteration` (a resumed run re-creates the rest);
/// `csv`: a header line first and the iteration in the first column, else JSON lines. A torn
/// last line from a kill is dropped first (recoverAppendedLog, with a message).
void truncateLog(const std::string& path, int iteration, bool csv);

/// A training checkpoint: the weights of one module under `key`, the optimizer, torch's CPU
/// generator and a JSON state (iteration, own RNG, options...), written atomically.
void writeCheckpoint(const std::string& path, const std::string& key, const torch::nn::Module& module,
                     const torch::optim::Optimizer& optim, const nlohmann::json& state);
/// The JSON state of a checkpoint whose module is stored under `key` (read first: it holds the
/// config the module is built with). IoError when the file is missing; FormatError naming it
/// when unreadable or of another kind (no `key` weights or no state: an agent file, another
/// trainer's checkpoint).
nlohmann::json readCheckpointState(const std::string& path, const std::string& key);
/// Restores the module under `key`, the optimizer and torch's CPU generator from a checkpoint.
void restoreCheckpoint(const std::string& path, const std::string& key, torch::nn::Module& module,
                       torch::optim::Optimizer& optim);

}  // namespace justask::train
