#include "justask/serve/static_files.h"

#include <filesystem>
#include <system_error>
#include <vector>

namespace justask::serve {

namespace fs = std::filesystem;

std::string staticContentType(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".ico") return "image/x-icon";
  return "";
}

std::optional<std::string> resolveStaticPath(const std::string& root, const std::string& urlPath) {
  if (urlPath.empty() || urlPath[0] != '/' || urlPath.size() > 256) return std::nullopt;
  std::string rel = urlPath.substr(1);
  if (rel.empty()) rel = "index.html";
  // Plain names only: anything encoded, escaped or absolute is refused here.
  for (const char c : rel) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                       c == '_' || c == '.' || c == '/';
    if (!plain) return std::nullopt;
  }
  std::vector<std::string> segments;
  for (size_t start = 0; start <= rel.size();) {
    const size_t end = std::min(rel.find('/', start), rel.size());
    const std::string seg = rel.substr(start, end - start);
    if (seg.empty() || seg[0] == '.') return std::nullopt;  // "//", "/./", "..", hidden files
    segments.push_back(seg);
    start = end + 1;
  }
  if (staticContentType(segments.back()).empty()) return std::nullopt;
  // Walk down from the root: no symlink on the way (in or out), a regular file at the end.
  std::error_code ec;
  fs::path cur = fs::path(root);
  if (!fs::is_directory(fs::symlink_status(cur, ec)) || ec) return std::nullopt;
  for (size_t i = 0; i < segments.size(); ++i) {
    cur /= segments[i];
    const fs::file_status st = fs::symlink_status(cur, ec);
    if (ec || fs::is_symlink(st)) return std::nullopt;
    const bool last = i + 1 == segments.size();
    if (last ? !fs::is_regular_file(st) : !fs::is_directory(st)) return std::nullopt;
  }
  const fs::path canonRoot = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path canon = fs::canonical(cur, ec);
  if (ec) return std::nullopt;
  const auto rootStr = canonRoot.string() + "/";
  if (canon.string().compare(0, rootStr.size(), rootStr) != 0) return std::nullopt;
  return canon.string();
}

}  // namespace justask::serve
