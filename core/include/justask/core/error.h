#pragma once
// Typed exceptions for bad input (docs/ARCHITECTURE.md, "Errors"). Programmer bugs use assert.

#include <stdexcept>
#include <string>

namespace justask {

/// Base of every error justask throws for bad input or a failed environment.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// A file could not be opened, read or written.
class IoError : public Error {
 public:
  explicit IoError(const std::string& message) : Error(message) {}
};

/// A file's content is malformed. The message is "<file>: <where>: <what>".
class FormatError : public Error {
 public:
  FormatError(std::string file, std::string where, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  std::string file_;
  std::string where_;
};

/// A value given by the caller is invalid (out of range, unknown id, wrong size...).
class InvalidArgument : public Error {
 public:
  explicit InvalidArgument(const std::string& message) : Error(message) {}
};

/// An id (scan, viewpoint, episode) that is not known.
class NotFound : public InvalidArgument {
 public:
  explicit NotFound(const std::string& message) : InvalidArgument(message) {}
};

}  // namespace justask
