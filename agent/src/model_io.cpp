#include "justask/agent/model_io.h"

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "justask/core/error.h"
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
  const std::string tmp = path + ".tmp";
  try {
    ar.save_to(tmp);
  } catch (const c10::Error& e) {
    throw IoError("cannot write " + tmp + ": " + e.what_without_backtrace());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

void saveAgent(const std::string& path, EnvDropModel& model, nlohmann::json meta) {
  meta["model"] = model->config().toJson();
  meta["format"] = "justask-agent-1";
  torch::serialize::OutputArchive ar;
  torch::serialize::OutputArchive weights;
  model->save(weights);
  ar.write("weights", weights);
  writeString(ar, "meta", meta.dump());
  saveArchiveAtomic(ar, path);
}

LoadedAgent loadAgent(const std::string& path) {
  if (!std::filesystem::exists(path)) throw IoError("agent file not found: " + path);
  LoadedAgent out;
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path);
    out.meta = parseJson(readString(ar, "meta"), path);
    if (!out.meta.contains("model")) throw FormatError(path, "header", "no 'model' key");
    out.model = EnvDropModel(ModelConfig::fromJson(out.meta["model"]));
    torch::serialize::InputArchive weights;
    ar.read("weights", weights);
    out.model->load(weights);
  } catch (const c10::Error& e) {
    throw FormatError(path, "archive", std::string("not a justask agent file (") + e.what_without_backtrace() + ")");
  }
  return out;
}

}  // namespace justask::agent
