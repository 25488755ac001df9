#pragma once
// A benchmark's scratch folder under the system's temporary folder, removed with everything in
// it when the benchmark ends (also when it fails).

#include <string>

namespace justask::bench {

class ScratchDir {
 public:
  /// Creates <tmp>/<prefix><pid>.
  explicit ScratchDir(const std::string& prefix);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace justask::bench
