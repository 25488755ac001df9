#include "justask/agent/model_io.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"

namespace justask::agent {

void writeString(torch::serialize::OutputArchive& ar, const std::string& key, const std::string& value) {
  auto t = torch::empty({int64_t(value.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr<uint8_t>(), value.data(), value.size());
  ar.write(key, t, /*is_buffer=*/true);
}

std::string readString(torch::serialize::InputArchive& ar, const std::string& key) {
  torch::Tensor t;
  ar.read(key, t, /*is_buffer=*/true);
  t = t.contiguous();
  return std::string(reinterpret_cast<const char*>(t.data_ptr<uint8_t>()), size_t(t.numel()));
}

void saveArchiveAtomic(torch::serialize::OutputArchive& ar, const std::string& path) {
  // Streamed into an AtomicFile (a unique temporary name, every write checked, fsync, rename):
  // a kill or a full disk never leaves a short archive under `path`. After a failed write the
  // rest is swallowed, not refused: torch's zip writer, told of a short write, throws again from
  // its destructor and terminates the process. The IoError (naming `path`) is thrown afterwards.
  AtomicFile file(path);
  std::exception_ptr writeError;
  const auto sink = [&](const void* data, size_t size) -> size_t {
    if (!writeError) {
      try {
        file.write(static_cast<const char*>(data), size);
      } catch (...) {
        writeError = std::current_exception();
      }
    }
    return size;
  };
  try {
    ar.save_to(sink);
  } catch (const c10::Error& e) {
    if (writeError) std::rethrow_exception(writeError);
    throw IoError(path + ": cannot write: " + e.what_without_backtrace());
  }
  if (writeError) std::rethrow_exception(writeError);
  file.commit();
}

void saveModuleFile(const std::string& path, torch::nn::Module& module, const nlohmann::json& meta) {
  torch::serialize::OutputArchive ar;
  torch::serialize::OutputArchive weights;
  module.save(weights);
  ar.write("weights", weights);
  writeString(ar, "meta", meta.dump());
  saveArchiveAtomic(ar, path);
}

nlohmann::json loadModuleFile(const std::string& path, const std::string& what,
                              const std::function<torch::nn::Module&(const nlohmann::json& meta)>& make) {
  if (!std::filesystem::exists(path)) throw IoError(what + " file not found: " + path);
  requireRegularFile(path);
  nlohmann::json meta;
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path);
    meta = parseJson(readString(ar, "meta"), path);
    if (!meta.contains("model")) throw FormatError(path, "header", "no 'model' key");
    torch::nn::Module& m = make(meta);
    torch::serialize::InputArchive weights;
    ar.read("weights", weights);
    m.load(weights);
  } catch (const c10::Error& e) {
    throw FormatError(path, "archive", "not a justask " + what + " file (" + e.what_without_backtrace() + ")");
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path, "header", e.what());
  } catch (const InvalidArgument& e) {
    // The header's model config (unknown key, bad value): named with the file it came from.
    throw FormatError(path, "header", e.what());
  }
  return meta;
}

void saveAgent(const std::string& path, EnvDropModel& model, nlohmann::json meta) {
  meta["model"] = model->config().toJson();
  meta["format"] = "justask-agent-1";
  saveModuleFile(path, *model, meta);
}

LoadedAgent loadAgent(const std::string& path) {
  LoadedAgent out;
  out.meta = loadModuleFile(path, "agent", [&](const nlohmann::json& meta) -> torch::nn::Module& {
    out.model = EnvDropModel(ModelConfig::fromJson(meta["model"]));
    return *out.model;
  });
  return out;
}

}  // namespace justask::agent
