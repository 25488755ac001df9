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

/// `obj[key]` as an int in [lo, hi], or `fallback` when `obj` has no `key`. Throws
/// FormatError(source, where, "key '<key>': expected an integer in [lo, hi], got <value>").
int intKeyIn(const nlohmann::json& obj, const char* key, int fallback, int64_t lo, int64_t hi,
             const std::string& source, const std::string& where);
/// `obj[key]` as a string, or `fallback` when absent; FormatError naming the key otherwise.
std::string stringKey(const nlohmann::json& obj, const char* key, const std::string& fallback,
                      const std::string& source, const std::string& where);

}  // namespace justask
