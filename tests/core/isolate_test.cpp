#include "justask/core/isolate.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "justask/core/error.h"

namespace {

TEST(RunIsolated, ReturnsWhenTheCheckPasses) {
  int calls = 0;
  justask::runIsolated("f.h5", "the library", [&] { ++calls; });
  EXPECT_EQ(calls, 0);  // the check ran in the child: the caller's memory is untouched
}

TEST(RunIsolated, FormatErrorComesBackWithItsFields) {
  try {
    justask::runIsolated("store.h5", "the library",
                         [] { throw justask::FormatError("store.h5", "dataset 'a_b'", "shape (2,), expected (36, D)"); });
    FAIL() << "no error";
  } catch (const justask::FormatError& e) {
    EXPECT_EQ(e.file(), "store.h5");
    EXPECT_EQ(e.where(), "dataset 'a_b'");
    EXPECT_STREQ(e.what(), "store.h5: dataset 'a_b': shape (2,), expected (36, D)");
  }
}

TEST(RunIsolated, ErrorKindsAreKept) {
  EXPECT_THROW(justask::runIsolated("f", "lib", [] { throw justask::IoError("f: cannot open"); }), justask::IoError);
  EXPECT_THROW(justask::runIsolated("f", "lib", [] { throw justask::NotFound("f: no key x"); }), justask::NotFound);
  EXPECT_THROW(justask::runIsolated("f", "lib", [] { throw justask::InvalidArgument("f: bad"); }),
               justask::InvalidArgument);
  try {
    justask::runIsolated("f.bin", "lib", [] { throw std::runtime_error("H5 internal"); });
    FAIL() << "no error";
  } catch (const justask::Error& e) {
    EXPECT_STREQ(e.what(), "f.bin: H5 internal");
  }
}

TEST(RunIsolated, ACrashInTheChildIsAFormatErrorNamingTheFile) {
  try {
    justask::runIsolated("bad.h5", "the HDF5 library", [] {
      std::fflush(nullptr);
      std::raise(SIGSEGV);
    });
    FAIL() << "no error";
  } catch (const justask::FormatError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), "bad.h5");
    EXPECT_NE(what.find("the HDF5 library crashed reading it"), std::string::npos) << what;
  }
}

TEST(RunIsolated, AChildThatExitsIsAnError) {
  try {
    justask::runIsolated("x.h5", "the library", [] { std::_Exit(7); });
    FAIL() << "no error";
  } catch (const justask::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("exit status 7"), std::string::npos) << e.what();
  }
}

}  // namespace
