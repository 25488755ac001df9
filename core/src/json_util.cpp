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

}  // namespace justask
