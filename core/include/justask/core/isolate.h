#pragma once
// Running a third-party parser on an untrusted file in a child process
// (docs/RELIABILITY.md, "Fuzzing"): a library that crashes on a malformed file (HDF5 1.10's
// object-header parser does) takes down the child, and the caller gets an error naming the
// file instead of a signal.

#include <functional>
#include <string>

namespace justask {

/// Runs `check` in a forked child process and waits for it. A justask::Error thrown by
/// `check` is rethrown here with its kind (FormatError, IoError, InvalidArgument, NotFound)
/// and message; any other exception becomes an Error naming `file`; a child killed by a
/// signal becomes FormatError(file, "", "<library> crashed reading it (signal N) ..."). The
/// child ends with _exit: no atexit handlers, no second flush of the caller's stdio buffers.
/// Throws IoError when no child process can be started.
void runIsolated(const std::string& file, const std::string& library, const std::function<void()>& check);

}  // namespace justask
