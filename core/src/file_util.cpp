#include "justask/core/file_util.h"

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cstdlib>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "justask/core/error.h"

namespace justask {

namespace {

/// What kind of non-regular file `st` is, for messages.
const char* kindOf(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "a folder";
  if (S_ISFIFO(st.st_mode)) return "a FIFO";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "a device";
  return "not a regular file";
}

}  // namespace

void requireRegularFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IoError(path + ": cannot open for reading: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw IoError(path + ": is " + std::string(kindOf(st)) + ", expected a file");
}

std::string readFile(const std::string& path) {
  requireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(path + ": read failed");
  return ss.str();
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // Write through a symlink (the rename replaces its target, not the link); refuse what a
  // rename would silently turn into a regular file.
  for (int hops = 0; fs::is_symlink(fs::symlink_status(path_, ec)); ++hops) {
    const fs::path link(path_);
    const fs::path to = fs::read_symlink(link, ec);
    if (ec || hops == 40) throw IoError(path_ + ": cannot resolve symlink" + (ec ? ": " + ec.message() : ""));
    path_ = (to.is_absolute() ? to : link.parent_path() / to).lexically_normal().string();
  }
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw IoError(path_ + ": is " + std::string(kindOf(st)) + ", cannot write a file there");
  }
  const fs::path target(path_);
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw IoError(path_ + ": cannot create folder: " + ec.message());
  }
  // Unique per process and per object, so concurrent writers never share a temporary file.
  static std::atomic<unsigned long> counter{0};
  tmp_ = path_ + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(static_cast<FILE*>(file_));
  if (!committed_) std::remove(tmp_.c_str());
}

void AtomicFile::write(const char* data, size_t size) {
  if (!file_) {
    file_ = std::fopen(tmp_.c_str(), "wb");
    if (!file_) throw IoError(path_ + ": cannot open " + tmp_ + " for writing: " + std::strerror(errno));
  }
  if (size && std::fwrite(data, 1, size, static_cast<FILE*>(file_)) != size) {
    throw IoError(path_ + ": write failed: " + std::strerror(errno));
  }
}

void AtomicFile::commit() {
  if (file_) {
    FILE* f = static_cast<FILE*>(file_);
    file_ = nullptr;
    bool ok = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
    int err = ok ? 0 : errno;
    if (std::fclose(f) != 0 && ok) {
      ok = false;
      err = errno;
    }
    if (!ok) throw IoError(path_ + ": write failed: " + std::strerror(err));
  } else {
    // Written by name (or empty): sync what is there, create it if nothing is.
    const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError(path_ + ": cannot open " + tmp_ + ": " + std::strerror(errno));
    const bool ok = ::fsync(fd) == 0;
    const int err = errno;
    ::close(fd);
    if (!ok) throw IoError(path_ + ": fsync failed: " + std::strerror(err));
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    throw IoError(path_ + ": cannot rename temporary file into place: " + std::strerror(errno));
  }
  committed_ = true;
  // The rename is an entry in the folder: sync the folder too, so that the new name (not only
  // the new bytes) survives a machine crash. Best effort: some file systems refuse a folder's
  // fsync, and the file itself is in place either way.
  const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
  const int dirFd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dirFd >= 0) {
    (void)::fsync(dirFd);
    ::close(dirFd);
  }
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  AtomicFile f(path);
  f.write(content.data(), content.size());
  f.commit();
}

namespace {
// Whether process `pid` still runs: it exists and is not a zombie (a killed writer whose parent
// has not reaped it, e.g. in a container whose first process reaps nothing, is gone).
bool processRuns(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno == ESRCH) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!stat || !std::getline(stat, text)) return true;  // no /proc: trust kill()
  const size_t close = text.rfind(')');
  return !(close != std::string::npos && close + 2 < text.size() && (text[close + 2] == 'Z' || text[close + 2] == 'X'));
}

// Removes `dir`'s files named `<prefix>*.tmp.<pid>.<n>` whose writer process is gone.
void removeDeadWriters(const std::string& dir, const std::string& prefix) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const size_t at = name.rfind(".tmp.");
    if (at == std::string::npos || !e.is_regular_file(ec)) continue;
    // ".tmp.<pid>.<n>": the writer's process id.
    const std::string rest = name.substr(at + 5);
    const size_t dot = rest.find('.');
    if (dot == std::string::npos || dot == 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(rest.c_str(), &end, 10);
    if (end != rest.c_str() + dot || pid <= 0) continue;
    if (pid != long(::getpid()) && !processRuns(pid_t(pid))) fs::remove(e.path(), ec);
  }
}
}  // namespace

void removeStaleTemporaries(const std::string& dir) { removeDeadWriters(dir, ""); }

void removeStaleTemporariesOf(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : std::string(".");
  removeDeadWriters(dir, p.filename().string() + ".tmp.");
}

std::string joinPath(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace justask
