#include "justask/bench/scratch_dir.h"

#include <unistd.h>

#include <filesystem>

namespace justask::bench {

ScratchDir::ScratchDir(const std::string& prefix)
    : path_((std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()))).string()) {
  std::filesystem::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace justask::bench
