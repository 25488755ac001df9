#pragma once
// Whole-file reads and crash-safe writes (temporary file + rename).

#include <cstddef>
#include <string>

namespace justask {

/// Throws IoError naming the path unless it is an existing regular file (or a symlink to
/// one): a folder, a FIFO, a socket or a device node is refused before anything opens it
/// (a FIFO would block the reader). Every loader calls it before reading, libraries included.
void requireRegularFile(const std::string& path);

/// Reads a whole file (requireRegularFile first). Throws IoError naming the path when it
/// cannot be read.
std::string readFile(const std::string& path);

/// Writes `content` to `path` atomically: a temporary file in the same folder is written,
/// flushed and renamed over `path`, so readers never see a half-written file.
/// Creates missing parent folders. Throws IoError on failure.
void writeFileAtomic(const std::string& path, const std::string& content);

/// A file written under a unique temporary name in the folder of `path` and renamed over
/// `path` by commit() (after flush and fsync), so that readers never see a half-written file.
/// Without commit() (an error, an exception) the temporary file is removed. When `path` is
/// a symlink, the file it points to is replaced (the link stays); a folder, FIFO, socket or
/// device node at `path` is refused with an IoError naming it.
class AtomicFile {
 public:
  /// Creates missing parent folders. Throws IoError.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// The temporary file, for libraries that write by file name (HDF5); don't mix with write().
  const std::string& tempPath() const { return tmp_; }
  /// Appends bytes. Throws IoError.
  void write(const char* data, size_t size);
  /// Flushes, fsyncs and renames the temporary file over the final path. Throws IoError.
  void commit();

 private:
  std::string path_, tmp_;
  void* file_ = nullptr;  // FILE*, opened by the first write()
  bool committed_ = false;
};

/// Removes the temporary files of AtomicFile writers that died in `dir` (a kill leaves
/// `<name>.tmp.<pid>.<n>` behind): those whose process is gone. Not recursive; a missing folder
/// is fine. Resumable jobs call it on their output folders at start.
void removeStaleTemporaries(const std::string& dir);
/// The same for the temporaries of one output file only (`<path>.tmp.<pid>.<n>`): for a job
/// whose output shares a folder with the user's own files.
void removeStaleTemporariesOf(const std::string& path);

/// `dir/name` with one separator.
std::string joinPath(const std::string& dir, const std::string& name);

/// The extension of `path` in lower case with its dot (".h5" for "a/B.H5"; "" when none).
std::string lowerExtension(const std::string& path);

}  // namespace justask
