#pragma once
// Appended logs (work logs, journals, interaction and training logs): one record per append,
// on disk when append() returns, and a torn tail (a kill or a full disk inside a write) cut
// off before anything is appended again.

#include <cstddef>
#include <string>

namespace justask {

/// What recoverAppendedLog found at the end of a log.
struct LogRecovery {
  size_t keptBytes = 0;     ///< the file's size afterwards
  size_t droppedBytes = 0;  ///< bytes of a torn last line, removed (0: none)
};

/// Cuts a torn last line off an appended text log: the bytes after its last '\n' (a record
/// that a kill interrupted). Says so on stderr ("<path>: dropped a torn last line (N bytes)
/// left by an interrupted run"). A missing file is left missing. Throws IoError naming the
/// file when it cannot be read or truncated.
LogRecovery recoverAppendedLog(const std::string& path);

/// Truncates `path` to its first `size` bytes, saying why on stderr (`what`: "a torn record"),
/// for logs with their own record format (the feature work log). Throws IoError.
void truncateAppendedLog(const std::string& path, size_t size, const std::string& what);

/// An append-only file: each append() is one write() of the whole record followed by fdatasync,
/// so a record is on disk when it returns. A write that fails part way (a full disk: EFBIG,
/// ENOSPC) is rolled back to the record's start before the IoError (naming the file) is thrown,
/// so the file never ends in a half record that a later run would read.
class AppendLog {
 public:
  /// Opens `path` for appending (creating it; `truncate`: empty it first). Throws IoError.
  explicit AppendLog(std::string path, bool truncate = false);
  ~AppendLog();
  AppendLog(const AppendLog&) = delete;
  AppendLog& operator=(const AppendLog&) = delete;
  /// Appends `bytes` as they are (binary records). Throws IoError.
  void append(const std::string& bytes);
  /// Appends `line` and a '\n'. Throws IoError.
  void appendLine(const std::string& line);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

/// Opens, appends one line, syncs and closes: for logs written now and then (a server's).
void appendLineTo(const std::string& path, const std::string& line);

}  // namespace justask
