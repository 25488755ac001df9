#pragma once
// Agent weight files: one libtorch archive holding the parameters and buffers plus a JSON
// header (the model config, the policy it was trained for, training facts). Written
// atomically.

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <functional>
#include <string>

#include "justask/agent/model.h"

namespace justask::agent {

/// Writes `model` and `meta` (which gets "model" = the config) to `path` atomically.
void saveAgent(const std::string& path, EnvDropModel& model, nlohmann::json meta);

/// A loaded agent file.
struct LoadedAgent {
  EnvDropModel model{nullptr};
  nlohmann::json meta;
};
/// Reads an agent file; throws IoError / FormatError naming the file.
LoadedAgent loadAgent(const std::string& path);

/// Stores a string as a uint8 tensor in an archive and reads it back.
void writeString(torch::serialize::OutputArchive& ar, const std::string& key, const std::string& value);
std::string readString(torch::serialize::InputArchive& ar, const std::string& key);

/// A module file: `weights` (the module's parameters and buffers) and `meta` (JSON), written
/// atomically; and its reader, which builds the module from the meta with `make` (IoError /
/// FormatError naming the file; `what` is "agent", "speaker", ...).
void saveModuleFile(const std::string& path, torch::nn::Module& module, const nlohmann::json& meta);
nlohmann::json loadModuleFile(const std::string& path, const std::string& what,
                              const std::function<torch::nn::Module&(const nlohmann::json& meta)>& make);

/// Saves an archive to `path` through a temporary file and a rename.
void saveArchiveAtomic(torch::serialize::OutputArchive& ar, const std::string& path);

}  // namespace justask::agent
