#include "justask/core/append_log.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "justask/core/error.h"

namespace justask {

namespace {

std::string errnoText(int err) { return std::strerror(err); }

}  // namespace

void truncateAppendedLog(const std::string& path, size_t size, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IoError(path + ": cannot open: " + errnoText(errno));
  if (size_t(st.st_size) <= size) return;
  if (::truncate(path.c_str(), off_t(size)) != 0) throw IoError(path + ": cannot truncate: " + errnoText(errno));
  std::fprintf(stderr, "%s: dropped %s (%zu bytes) left by an interrupted run\n", path.c_str(), what.c_str(),
               size_t(st.st_size) - size);
}

LogRecovery recoverAppendedLog(const std::string& path) {
  LogRecovery r;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return r;
    throw IoError(path + ": cannot open for reading: " + errnoText(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw IoError(path + ": is not a regular file");
  }
  // Read backwards from the end to the last '\n'.
  const off_t size = st.st_size;
  off_t end = size;
  char buf[4096];
  off_t lastNewline = -1;
  while (end > 0 && lastNewline < 0) {
    const off_t start = end > off_t(sizeof(buf)) ? end - off_t(sizeof(buf)) : 0;
    const ssize_t n = ::pread(fd, buf, size_t(end - start), start);
    if (n != end - start) {
      ::close(fd);
      throw IoError(path + ": read failed");
    }
    for (ssize_t i = n - 1; i >= 0; --i) {
      if (buf[i] == '\n') {
        lastNewline = start + i;
        break;
      }
    }
    end = start;
  }
  ::close(fd);
  r.keptBytes = size_t(lastNewline + 1);
  r.droppedBytes = size_t(size) - r.keptBytes;
  if (r.droppedBytes) truncateAppendedLog(path, r.keptBytes, "a torn last line");
  return r;
}

AppendLog::AppendLog(std::string path, bool truncate) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC | (truncate ? O_TRUNC : 0), 0644);
  if (fd_ < 0) throw IoError(path_ + ": cannot open for appending: " + errnoText(errno));
}

AppendLog::~AppendLog() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendLog::append(const std::string& bytes) {
  const off_t start = ::lseek(fd_, 0, SEEK_END);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      // Roll back the part written, so the log ends at a whole record.
      if (start >= 0 && ::ftruncate(fd_, start) != 0) {
        throw IoError(path_ + ": cannot append (" + errnoText(err) + ") nor cut the half record off: " +
                      errnoText(errno));
      }
      throw IoError(path_ + ": cannot append: " + errnoText(err));
    }
    done += size_t(n);
  }
  if (::fdatasync(fd_) != 0) throw IoError(path_ + ": cannot sync: " + errnoText(errno));
}

void AppendLog::appendLine(const std::string& line) { append(line + "\n"); }

void appendLineTo(const std::string& path, const std::string& line) { AppendLog(path).appendLine(line); }

}  // namespace justask
