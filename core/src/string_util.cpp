#include "justask/core/string_util.h"

#include <sstream>

namespace justask {

std::vector<std::string> splitList(const std::string& text, char separator, bool dropEmpty) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, separator)) {
    if (!dropEmpty || !item.empty()) out.push_back(item);
  }
  return out;
}

std::string joinList(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

}  // namespace justask
