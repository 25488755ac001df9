#include "justask/core/isolate.h"

#include <cerrno>
#include <cstring>
#include <exception>
#include <string>

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "justask/core/error.h"

namespace justask {

namespace {

// The child's report: one kind letter, then the fields separated by '\0'.
void writeAll(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += size_t(n);
  }
}

std::string report(const std::exception& e) {
  const std::string msg = e.what();
  if (const auto* f = dynamic_cast<const FormatError*>(&e)) {
    // Split the message back into file, where and what (FormatError's "<file>: <where>: <what>").
    std::string prefix = f->file() + (f->where().empty() ? "" : ": " + f->where()) + ": ";
    const std::string what = msg.compare(0, prefix.size(), prefix) == 0 ? msg.substr(prefix.size()) : msg;
    return std::string("F") + f->file() + '\0' + f->where() + '\0' + what;
  }
  if (dynamic_cast<const NotFound*>(&e)) return "N" + msg;
  if (dynamic_cast<const InvalidArgument*>(&e)) return "A" + msg;
  if (dynamic_cast<const IoError*>(&e)) return "I" + msg;
  if (dynamic_cast<const Error*>(&e)) return "E" + msg;
  return "X" + msg;
}

[[noreturn]] void rethrow(const std::string& file, const std::string& r) {
  const char kind = r.empty() ? 'X' : r[0];
  const std::string body = r.empty() ? "no report" : r.substr(1);
  switch (kind) {
    case 'F': {
      const size_t a = body.find('\0');
      const size_t b = a == std::string::npos ? a : body.find('\0', a + 1);
      if (b == std::string::npos) throw FormatError(file, "", body);
      throw FormatError(body.substr(0, a), body.substr(a + 1, b - a - 1), body.substr(b + 1));
    }
    case 'N': throw NotFound(body);
    case 'A': throw InvalidArgument(body);
    case 'I': throw IoError(body);
    case 'E': throw Error(body);
    default: throw Error(file + ": " + body);
  }
}

}  // namespace

void runIsolated(const std::string& file, const std::string& library, const std::function<void()>& check) {
  int fds[2];
  if (::pipe(fds) != 0) throw IoError(file + ": cannot make a pipe to check it in a child process: " + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw IoError(file + ": cannot start a child process to check it: " + std::strerror(err));
  }
  if (pid == 0) {
    ::close(fds[0]);
    int code = 0;
    try {
      check();
    } catch (const std::exception& e) {
      writeAll(fds[1], report(e));
      code = 1;
    } catch (...) {
      writeAll(fds[1], "Xan unknown exception");
      code = 1;
    }
    ::close(fds[1]);
    ::_exit(code);
  }
  ::close(fds[1]);
  std::string r;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    r.append(buf, size_t(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw IoError(file + ": lost the child process checking it: " + std::strerror(errno));
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = ::strsignal(sig);
    throw FormatError(file, "", library + " crashed reading it (signal " + std::to_string(sig) + ", " +
                                    (name ? name : "unknown") + "): the file is malformed");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  if (r.empty()) {
    throw FormatError(file, "", library + " ended the process checking it (exit status " +
                                    std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
  rethrow(file, r);
}

}  // namespace justask
