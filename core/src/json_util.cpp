#include "justask/core/json_util.h"

#include "justask/core/error.h"

namespace justask {

nlohmann::json parseJson(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(source, "byte " + std::to_string(e.byte), std::string("malformed JSON: ") + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(source, "", std::string("malformed JSON: ") + e.what());
  }
}

bool isIntegerIn(const nlohmann::json& v, int64_t lo, int64_t hi) {
  if (!v.is_number_integer()) return false;
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    return hi >= 0 && u <= uint64_t(hi) && (lo <= 0 || u >= uint64_t(lo));
  }
  const int64_t i = v.get<int64_t>();
  return lo <= i && i <= hi;
}

}  // namespace justask
