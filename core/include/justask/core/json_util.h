#pragma once
// JSON parsing with the project's error convention.

#include <string>

#include <nlohmann/json.hpp>

namespace justask {

/// Parses JSON text. Throws FormatError "<source>: byte N: malformed JSON: ..." on a syntax
/// error or a number that does not fit (e.g. 1e999).
nlohmann::json parseJson(const std::string& text, const std::string& source);

}  // namespace justask
