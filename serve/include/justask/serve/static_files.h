#pragma once
// The page's static files: which URL path maps to which file of the app's folder, and nothing
// else. Only plain relative names (letters, digits, '-', '_', '.', '/'; no segment starting
// with '.', so no ".."), no symlinks on the way, regular files of a known type. Everything
// else is not found (404), directories included (no listings).

#include <optional>
#include <string>

namespace justask::serve {

/// The file under `root` that the (decoded) URL path serves ("/" = index.html), or none.
std::optional<std::string> resolveStaticPath(const std::string& root, const std::string& urlPath);
/// The Content-Type of a served file by its extension ("" = not a type the app serves).
std::string staticContentType(const std::string& path);

}  // namespace justask::serve
