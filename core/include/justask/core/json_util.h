#pragma once
// JSON parsing with the project's error convention.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace justask {

/// Parses JSON text. Throws FormatError "<source>: byte N: malformed JSON: ..." on a syntax
/// error or a number that does not fit (e.g. 1e999).
nlohmann::json parseJson(const std::string& text, const std::string& source);

/// Whether `v` is a JSON integer in [lo, hi], compared in 64 bits before any narrowing (so
/// 2^32 is not taken as 0, nor 2^64 - 1 as -1). Check this before `v.get<int>()`.
bool isIntegerIn(const nlohmann::json& v, int64_t lo, int64_t hi);

}  // namespace justask
