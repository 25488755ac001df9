#pragma once
// Whole-file reads and crash-safe writes (temporary file + rename).

#include <string>

namespace justask {

/// Reads a whole file. Throws IoError naming the path when it cannot be read.
std::string readFile(const std::string& path);

/// Writes `content` to `path` atomically: a temporary file in the same folder is written,
/// flushed and renamed over `path`, so readers never see a half-written file.
/// Creates missing parent folders. Throws IoError on failure.
void writeFileAtomic(const std::string& path, const std::string& content);

/// `dir/name` with one separator.
std::string joinPath(const std::string& dir, const std::string& name);

}  // namespace justask
