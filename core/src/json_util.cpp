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

int intKeyIn(const nlohmann::json& obj, const char* key, int fallback, int64_t lo, int64_t hi,
             const std::string& source, const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  const nlohmann::json& v = obj[key];
  if (!isIntegerIn(v, lo, hi)) {
    throw FormatError(source, where, std::string("key '") + key + "': expected an integer in [" + std::to_string(lo) +
                                         ", " + std::to_string(hi) + "], got " + v.dump().substr(0, 40));
  }
  return int(v.get<int64_t>());
}

std::string stringKey(const nlohmann::json& obj, const char* key, const std::string& fallback,
                      const std::string& source, const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  const nlohmann::json& v = obj[key];
  if (!v.is_string()) throw FormatError(source, where, std::string("key '") + key + "': expected a string, got " + v.dump().substr(0, 40));
  return v.get<std::string>();
}

}  // namespace justask
