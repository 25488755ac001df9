#include "justask/core/error.h"

namespace justask {

namespace {
std::string formatMessage(const std::string& file, const std::string& where,
                          const std::string& what) {
  std::string msg = file;
  if (!where.empty()) msg += ": " + where;
  msg += ": " + what;
  return msg;
}
}  // namespace

FormatError::FormatError(std::string file, std::string where, const std::string& what)
    : Error(formatMessage(file, where, what)), file_(std::move(file)), where_(std::move(where)) {}

}  // namespace justask
