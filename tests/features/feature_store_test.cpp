#include "justask/features/feature_store.h"

#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/resource.h>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "../test_util.h"

namespace justask::features {
namespace {

using justask::testing::freshDir;
using justask::testing::messageOf;

// The test's own base64 encoder, bit by bit (independent of the library's).
std::string b64(const std::vector<float>& values) {
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> bytes;
  for (float f : values) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    for (int b = 0; b < 4; ++b) bytes.push_back(static_cast<unsigned char>(u >> (8 * b)));
  }
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (unsigned char c : bytes) {
    acc = (acc << 8) | c;
    bits += 8;
    while (bits >= 6) {
      bits -= 6;
      out += kAlphabet[(acc >> bits) & 63];
    }
  }
  if (bits > 0) out += kAlphabet[(acc << (6 - bits)) & 63];
  while (out.size() % 4) out += '=';
  return out;
}

std::vector<float> rowValues(int row, int n) {
  std::vector<float> v(n);
  for (int i = 0; i < n; ++i) v[i] = (i * 0.25f - 3.0f) * (row == 0 ? 1.0f : -2.0f);
  return v;
}

ViewpointFeatures makeVp(const std::string& scan, const std::string& vp, int dim, float seed) {
  ViewpointFeatures f;
  f.scan = scan;
  f.viewpoint = vp;
  f.data.resize(36 * dim);
  for (std::size_t i = 0; i < f.data.size(); ++i)
    f.data[i] = std::sin(seed + 0.37f * static_cast<float>(i)) * (1.0f + seed);
  return f;
}

FeatureStore sampleStore(int dim) {
  FeatureStore s;
  s.put(makeVp("zsNo4HB9uLZ", "b2d6a9f2c1e24e9a8f6c0c3a1f2b4d5e", dim, 0.5f));
  s.put(makeVp("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c", dim, 1.5f));
  ViewpointFeatures odd = makeVp("17DRP5sb8fy", "08c774f20c984008882da2b8547850eb", dim, 2.5f);
  odd.imageW = 224;
  odd.imageH = 224;
  odd.vfov = 62.5;
  s.put(odd);
  return s;
}

bool havePython(const std::string& module) {
  const std::string cmd = "/usr/bin/python3 -c 'import " + module + "' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

TEST(FeatureStore, PutGetAndKeys) {
  FeatureStore s = sampleStore(4);
  EXPECT_EQ(s.dim(), 4);
  EXPECT_EQ(s.size(), 3u);
  EXPECT_TRUE(s.contains("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c"));
  EXPECT_FALSE(s.contains("17DRP5sb8fy", "nope"));
  const auto keys = s.keys();
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[0], "17DRP5sb8fy_08c774f20c984008882da2b8547850eb");
  EXPECT_EQ(keys[2], "zsNo4HB9uLZ_b2d6a9f2c1e24e9a8f6c0c3a1f2b4d5e");
  const ViewpointFeatures ref = makeVp("x", "y", 4, 1.5f);
  EXPECT_EQ(std::memcmp(s.get("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c"), ref.data.data(),
                        ref.data.size() * 4),
            0);
  const std::string msg = messageOf<NotFound>([&] { s.get("scanX", "vpY"); });
  EXPECT_NE(msg.find("scanX_vpY"), std::string::npos) << msg;
}

TEST(FeatureStore, MixedDimensionIsAnError) {
  FeatureStore s;
  s.put(makeVp("s", "a", 4, 0));
  const std::string msg = messageOf<InvalidArgument>([&] { s.put(makeVp("s", "b", 5, 0)); });
  EXPECT_NE(msg.find("s_b"), std::string::npos) << msg;
  EXPECT_NE(msg.find("180"), std::string::npos) << msg;  // 36 x 5 given
  EXPECT_NE(msg.find("144"), std::string::npos) << msg;  // 36 x 4 expected
  ViewpointFeatures bad;
  bad.scan = "s";
  bad.viewpoint = "c";
  bad.data.resize(37);
  FeatureStore empty;
  EXPECT_NE(messageOf<InvalidArgument>([&] { empty.put(bad); }).find("s_c"), std::string::npos);
  EXPECT_EQ(s.size(), 1u);
}

TEST(FeatureStore, ReadsTheLegacyTsvLayoutWrittenByHand) {
  // Two rows, D = 4, exactly as R2R's precompute_img_features.py writes them through
  // csv.DictWriter(delimiter='\t'): no header, "\r\n" line ends, base64 of float32 LE.
  const std::vector<float> v0 = rowValues(0, 144), v1 = rowValues(1, 144);
  const std::string f0 = b64(v0), f1 = b64(v1);
  // Verified with: python3 -c "import base64,struct; v=[i*0.25-3.0 for i in range(144)];
  //   print(base64.b64encode(struct.pack('<144f',*v)).decode())"
  ASSERT_EQ(f0.size(), 768u);
  EXPECT_EQ(f0.substr(0, 40), "AABAwAAAMMAAACDAAAAQwAAAAMAAAOC/AADAvwAA");
  EXPECT_EQ(f0.substr(f0.size() - 12), "QgAAAkIAAANC");
  EXPECT_EQ(f1.substr(0, 40), "AADAQAAAsEAAAKBAAACQQAAAgEAAAGBAAABAQAAA");
  EXPECT_EQ(f1.substr(f1.size() - 12), "wgAAgsIAAIPC");

  const std::string dir = freshDir("fs_legacy");
  const std::string text = "17DRP5sb8fy\t10c252c90fa24ef3b698c6f54d984c5c\t640\t480\t60\t" + f0 +
                           "\r\n" + "17DRP5sb8fy\t08c774f20c984008882da2b8547850eb\t640\t480\t60\t" +
                           f1 + "\r\n";
  writeFileAtomic(dir + "/legacy.tsv", text);
  const FeatureStore s = readTsv(dir + "/legacy.tsv");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.dim(), 4);
  const ViewpointFeatures& e = s.entry("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c");
  EXPECT_EQ(e.imageW, 640);
  EXPECT_EQ(e.imageH, 480);
  EXPECT_EQ(e.vfov, 60.0);
  for (int i = 0; i < 144; ++i) {
    ASSERT_EQ(e.values()[i], v0[i]) << i;
    ASSERT_EQ(s.get("17DRP5sb8fy", "08c774f20c984008882da2b8547850eb")[i], v1[i]) << i;
  }
  // Rewriting gives the same bytes (rows in key order: 08c7... sorts first).
  const std::string sorted = "17DRP5sb8fy\t08c774f20c984008882da2b8547850eb\t640\t480\t60\t" + f1 +
                             "\r\n" + "17DRP5sb8fy\t10c252c90fa24ef3b698c6f54d984c5c\t640\t480\t60\t" +
                             f0 + "\r\n";
  writeTsv(s, dir + "/rewritten.tsv");
  EXPECT_EQ(readFile(dir + "/rewritten.tsv"), sorted);

  // "\n" line ends (files rewritten on Linux) read the same.
  std::string lf = text;
  for (std::size_t p; (p = lf.find("\r\n")) != std::string::npos;) lf.erase(p, 1);
  writeFileAtomic(dir + "/lf.tsv", lf);
  const FeatureStore s2 = readTsv(dir + "/lf.tsv");
  ASSERT_EQ(s2.size(), 2u);
  EXPECT_EQ(std::memcmp(s2.get("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c"), v0.data(), 576),
            0);
}

TEST(FeatureStore, TsvRoundTripIsByteIdentical) {
  const std::string dir = freshDir("fs_tsv_rt");
  const FeatureStore s = sampleStore(16);
  writeTsv(s, dir + "/a.tsv");
  const FeatureStore r = readTsv(dir + "/a.tsv");
  ASSERT_EQ(r.size(), s.size());
  EXPECT_EQ(r.dim(), 16);
  for (const auto& kv : s.entries()) {
    const ViewpointFeatures& e = r.entry(kv.second.scan, kv.second.viewpoint);
    EXPECT_EQ(e.imageW, kv.second.imageW);
    EXPECT_EQ(e.imageH, kv.second.imageH);
    EXPECT_EQ(e.vfov, kv.second.vfov);
    ASSERT_EQ(e.size(), kv.second.size());
    EXPECT_EQ(std::memcmp(e.values(), kv.second.values(), e.size() * 4), 0);
  }
  saveFeatureStore(r, dir + "/b.tsv");
  const std::string a = readFile(dir + "/a.tsv");
  EXPECT_EQ(readFile(dir + "/b.tsv"), a);
  EXPECT_NE(a.find("\t224\t224\t62.5\t"), std::string::npos);
  EXPECT_NE(a.find("\t640\t480\t60\t"), std::string::npos);
  EXPECT_EQ(a.substr(a.size() - 2), "\r\n");
  EXPECT_EQ(loadFeatureStore(dir + "/b.tsv").size(), 3u);
  // No temporary file is left behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
}

TEST(FeatureStore, BadTsvRowsNameTheLine) {
  const std::string dir = freshDir("fs_bad_tsv");
  const std::string good = "s1\tv1\t640\t480\t60\t" + b64(rowValues(0, 144)) + "\r\n";
  const std::string good8 = "s1\tv3\t640\t480\t60\t" + b64(rowValues(0, 288)) + "\r\n";
  struct Case {
    std::string second;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"s1\tv2\t640\t480\t" + b64(rowValues(1, 144)) + "\r\n", "found 5"},
      {"s1\tv2\t640\t480\t60\t" + b64(rowValues(1, 144)) + "\textra\r\n", "found 7"},
      {"s1\tv2\t640\t480\t60\t" + b64(rowValues(1, 144)).replace(100, 1, "*") + "\r\n",
       "invalid base64 character '*' at offset 100"},
      {"s1\tv2\t640\t480\t60\t" + b64(rowValues(1, 144)).substr(0, 767) + "\r\n",
       "not a multiple of 4"},
      {good8, "1152 bytes, expected 36 x 4 float32 = 576 bytes"},
      {"s1\tv2\t64o\t480\t60\t" + b64(rowValues(1, 144)) + "\r\n", "image_w"},
      {"s1\tv2\t640\t480\tsixty\t" + b64(rowValues(1, 144)) + "\r\n", "vfov"},
      {good, "duplicate viewpoint 's1_v1'"},
  };
  for (const Case& c : cases) {
    const std::string path = dir + "/bad.tsv";
    writeFileAtomic(path, good + c.second);
    const std::string msg = messageOf<FormatError>([&] { readTsv(path); });
    EXPECT_EQ(msg.rfind(path + ": line 2: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
  }
  // The first row fixes D: a size that is not 36 x D float32.
  writeFileAtomic(dir + "/odd.tsv", "s\tv\t640\t480\t60\t" + b64(std::vector<float>(37, 1.0f)) +
                                        "\n");
  const std::string msg = messageOf<FormatError>([&] { readTsv(dir + "/odd.tsv"); });
  EXPECT_NE(msg.find("line 1: features: 148 bytes, not 36 x D"), std::string::npos) << msg;
  EXPECT_NE(messageOf<IoError>([&] { readTsv(dir + "/missing.tsv"); }), "no error");
}

TEST(FeatureStore, Hdf5RoundTripFloat32IsExact) {
  const std::string dir = freshDir("fs_h5_32");
  const FeatureStore s = sampleStore(8);
  writeHdf5(s, dir + "/f.h5", Precision::Float32);
  const FeatureStore r = readHdf5(dir + "/f.h5");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.dim(), 8);
  EXPECT_EQ(r.keys(), s.keys());
  for (const auto& kv : s.entries()) {
    const ViewpointFeatures& e = r.entry(kv.second.scan, kv.second.viewpoint);
    EXPECT_EQ(e.imageW, kv.second.imageW);
    EXPECT_EQ(e.vfov, kv.second.vfov);
    ASSERT_EQ(e.size(), kv.second.size());
    EXPECT_EQ(std::memcmp(e.values(), kv.second.values(), e.size() * 4), 0);
  }
  // Through the extension dispatch too, and HDF5 -> TSV -> same bytes as direct TSV.
  saveFeatureStore(r, dir + "/g.hdf5");
  const FeatureStore g = loadFeatureStore(dir + "/g.hdf5");
  writeTsv(s, dir + "/direct.tsv");
  writeTsv(g, dir + "/via_h5.tsv");
  EXPECT_EQ(readFile(dir + "/via_h5.tsv"), readFile(dir + "/direct.tsv"));
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
}

TEST(FeatureStore, Float32Hdf5IsMappedNotReadAndOutlivesItsFileBeingReplaced) {
  const std::string dir = freshDir("fs_h5_map");
  const FeatureStore s = sampleStore(8);
  writeHdf5(s, dir + "/f.h5", Precision::Float32);
  const FeatureStore r = readHdf5(dir + "/f.h5");
  EXPECT_EQ(r.mappedEntries(), 3u);
  for (const auto& kv : r.entries()) {
    EXPECT_TRUE(kv.second.data.empty()) << kv.first;  // nothing copied
    ASSERT_NE(kv.second.shared, nullptr) << kv.first;
    EXPECT_TRUE(kv.second.inFile) << kv.first;
  }
  // A copy shares the mapping; the file replaced (atomic rename, as every writer here does)
  // or removed leaves the mapped values as they were read.
  const FeatureStore copy = r;
  FeatureStore other;
  for (const auto& kv : s.entries()) {
    ViewpointFeatures f = kv.second;
    f.data.assign(36 * 8, 7.0f);
    other.put(f);
  }
  writeHdf5(other, dir + "/f.h5", Precision::Float32);
  std::filesystem::remove(dir + "/f.h5");
  for (const auto& kv : s.entries()) {
    EXPECT_EQ(std::memcmp(copy.get(kv.second.scan, kv.second.viewpoint), kv.second.values(), 36 * 8 * 4), 0) << kv.first;
  }
  // Float16 values are converted into memory, not mapped.
  writeHdf5(s, dir + "/h.h5", Precision::Float16);
  const FeatureStore h = readHdf5(dir + "/h.h5");
  EXPECT_EQ(h.mappedEntries(), 0u);
  EXPECT_EQ(h.entry("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c").size(), 36u * 8);
  EXPECT_FALSE(h.entry("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c").inFile);
  // Replacing a mapped entry by a held one keeps the count right.
  FeatureStore mapped = copy;
  mapped.put(makeVp("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c", 8, 9.0f));
  EXPECT_EQ(mapped.mappedEntries(), 2u);
}

TEST(FeatureStore, EveryFloat16ValueConvertsExactlyInEitherByteOrder) {
  if (!havePython("h5py; import numpy"))
    GTEST_SKIP() << "h5py not available to /usr/bin/python3: float16 conversion test skipped";
  const std::string dir = freshDir("fs_h5_half");
  const std::string py = dir + "/make.py";
  // All 65,536 half bit patterns (then 20 again), as little- and big-endian float16, and
  // numpy's float32 of them.
  writeFileAtomic(py,
                  "import sys, h5py, numpy as np\n"
                  "bits = np.concatenate([np.arange(65536), np.arange(20)]).astype(np.uint16)\n"
                  "h = bits.view(np.float16).reshape(36, -1)\n"
                  "with h5py.File(sys.argv[1], 'w') as f:\n"
                  "    f['s_le'] = h\n"
                  "    f['s_be'] = h.astype('>f2')\n"
                  "    f['s_f32'] = h.astype(np.float32)\n");
  ASSERT_EQ(std::system(("/usr/bin/python3 '" + py + "' '" + dir + "/h.h5'").c_str()), 0);
  const FeatureStore r = readHdf5(dir + "/h.h5");
  ASSERT_EQ(r.dim(), 1821);
  const float* want = r.get("s", "f32");
  for (const char* key : {"le", "be"}) {
    const float* got = r.get("s", key);
    for (int i = 0; i < 36 * 1821; ++i) {
      if (std::isnan(want[i])) {
        ASSERT_TRUE(std::isnan(got[i])) << key << " " << i;
        continue;
      }
      std::uint32_t a, b;
      std::memcpy(&a, &want[i], 4);
      std::memcpy(&b, &got[i], 4);
      ASSERT_EQ(a, b) << key << " half bits " << (i % 65536) << ": " << got[i] << " against numpy's " << want[i];
    }
  }
}

TEST(FeatureStore, ChunkedCompressedAndBigEndianHdf5AreReadNotMapped) {
  if (!havePython("h5py; import numpy"))
    GTEST_SKIP() << "h5py not available to /usr/bin/python3: chunked HDF5 test skipped";
  const std::string dir = freshDir("fs_h5_chunked");
  const std::string py = dir + "/make.py";
  writeFileAtomic(py,
                  "import sys, h5py, numpy as np\n"
                  "v = np.arange(36 * 4, dtype=np.float32).reshape(36, 4)\n"
                  "with h5py.File(sys.argv[1], 'w', alignment_threshold=512, alignment_interval=64) as f:\n"
                  "    f.create_dataset('s_a', data=v, chunks=(6, 4), compression='gzip')\n"
                  "    f.create_dataset('s_b', data=v.astype('>f4'))\n"
                  "    f.create_dataset('s_c', data=v + 1)\n"
                  "with h5py.File(sys.argv[2], 'w') as f:\n"  // h5py's default: values at any byte
                  "    f.create_dataset('s_a', data=v, chunks=(6, 4), compression='gzip')\n"
                  "    f.create_dataset('s_d', data=v)\n"
                  "with h5py.File(sys.argv[2], 'r') as f:\n"
                  "    open(sys.argv[3], 'w').write(str(f['s_d'].id.get_offset()))\n");
  ASSERT_EQ(std::system(("/usr/bin/python3 '" + py + "' '" + dir + "/c.h5' '" + dir + "/u.h5' '" + dir + "/offset.txt'")
                            .c_str()),
            0);
  const FeatureStore r = readHdf5(dir + "/c.h5");
  EXPECT_EQ(r.mappedEntries(), 1u);  // s_c alone is contiguous little-endian float32
  EXPECT_TRUE(r.entry("s", "c").inFile);
  for (const char* v : {"a", "b", "c"}) {
    for (int i = 0; i < 144; ++i) ASSERT_EQ(r.get("s", v)[i], float(i) + (v[0] == 'c' ? 1.0f : 0.0f)) << v << i;
  }
  // Without alignment h5py puts values at any byte (here after the compressed chunks): values
  // at an offset that is not a multiple of 4 are read, not used in place.
  const long offset = std::stol(readFile(dir + "/offset.txt"));
  const FeatureStore u = readHdf5(dir + "/u.h5");
  EXPECT_EQ(u.mappedEntries(), offset % 4 == 0 ? 1u : 0u) << "s_d at byte " << offset;
  for (int i = 0; i < 144; ++i) ASSERT_EQ(u.get("s", "d")[i], float(i)) << i;
}

TEST(FeatureStore, Hdf5RoundTripFloat16WithinTolerance) {
  const std::string dir = freshDir("fs_h5_16");
  const FeatureStore s = sampleStore(32);
  writeHdf5(s, dir + "/f16.h5", Precision::Float16);
  EXPECT_LT(std::filesystem::file_size(dir + "/f16.h5"),
            [&] {
              writeHdf5(s, dir + "/f32.h5", Precision::Float32);
              return std::filesystem::file_size(dir + "/f32.h5");
            }());
  const FeatureStore r = readHdf5(dir + "/f16.h5");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.dim(), 32);
  double worst = 0;
  for (const auto& kv : s.entries()) {
    const float* got = r.get(kv.second.scan, kv.second.viewpoint);
    for (std::size_t i = 0; i < kv.second.data.size(); ++i) {
      const double want = kv.second.data[i];
      const double rel = std::fabs(got[i] - want) / std::max(std::fabs(want), 1e-2);
      worst = std::max(worst, rel);
    }
  }
  EXPECT_LE(worst, 1e-3);
  EXPECT_GT(worst, 0.0);  // it really was stored as half
}

TEST(FeatureStore, Hdf5WrongShapeNamesTheDataset) {
  if (!havePython("h5py; import numpy"))
    GTEST_SKIP() << "h5py not available to /usr/bin/python3: wrong-shape HDF5 test skipped";
  const std::string dir = freshDir("fs_h5_shape");
  const std::string py = dir + "/make.py";
  writeFileAtomic(py,
                  "import sys, h5py, numpy as np\n"
                  "with h5py.File(sys.argv[1], 'w') as f:\n"
                  "    f['s_a'] = np.zeros((36, 4), np.float32)\n"
                  "    f['s_b'] = np.zeros((" + std::string("35, 4") + "), np.float32)\n"
                  "with h5py.File(sys.argv[2], 'w') as f:\n"
                  "    f['s_a'] = np.ones((36, 4), np.float16)\n"
                  "    f['s_c'] = np.zeros((36, 4, 1), np.float32)\n"
                  "with h5py.File(sys.argv[3], 'w') as f:\n"
                  "    f['s_a'] = np.full((36, 4), 0.5, np.float16)\n");
  const std::string cmd = "/usr/bin/python3 '" + py + "' '" + dir + "/rows.h5' '" + dir +
                          "/rank.h5' '" + dir + "/half.h5'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::string msg = messageOf<FormatError>([&] { readHdf5(dir + "/rows.h5"); });
  EXPECT_NE(msg.find("dataset 's_b': shape (35, 4), expected (36, D)"), std::string::npos) << msg;
  msg = messageOf<FormatError>([&] { readHdf5(dir + "/rank.h5"); });
  EXPECT_NE(msg.find("dataset 's_c': shape (36, 4, 1)"), std::string::npos) << msg;
  // A float16 file written by numpy, without our attributes: key split at the last '_'.
  const FeatureStore h = readHdf5(dir + "/half.h5");
  ASSERT_TRUE(h.contains("s", "a"));
  EXPECT_EQ(h.get("s", "a")[143], 0.5f);
}

TEST(FeatureStore, Hdf5DeclaredShapesAreCheckedBeforeMemoryIsTaken) {
  if (!havePython("h5py; import numpy"))
    GTEST_SKIP() << "h5py not available to /usr/bin/python3: declared-shape HDF5 test skipped";
  const std::string dir = freshDir("fs_h5_declared");
  const std::string py = dir + "/make.py";
  // Datasets declared but never written: a file of a few KB claiming 9.6 GB of values.
  writeFileAtomic(py,
                  "import sys, h5py\n"
                  "with h5py.File(sys.argv[1], 'w') as f:\n"
                  "    f.create_dataset('s_a', (36, 2**26), 'f4')\n"
                  "with h5py.File(sys.argv[2], 'w') as f:\n"
                  "    f.create_dataset('s_a', (36, 2**21), 'f4')\n");
  ASSERT_EQ(std::system(("/usr/bin/python3 '" + py + "' '" + dir + "/big.h5' '" + dir + "/wide.h5'").c_str()), 0);
  ASSERT_LT(std::filesystem::file_size(dir + "/big.h5"), 100000u);
  std::string msg = messageOf<FormatError>([&] { readHdf5(dir + "/wide.h5"); });
  EXPECT_NE(msg.find("wide.h5: dataset 's_a': shape (36, 2097152): feature size over 1048576"), std::string::npos) << msg;
  msg = messageOf<FormatError>([&] { readHdf5(dir + "/big.h5"); });
  EXPECT_NE(msg.find("shape (36, 67108864): feature size over"), std::string::npos) << msg;
  // Under the cap but never written: the stored bytes are checked against the declared ones.
  writeFileAtomic(py,
                  "import sys, h5py\n"
                  "with h5py.File(sys.argv[1], 'w') as f:\n"
                  "    f.create_dataset('s_a', (36, 2**20), 'f4')\n");
  ASSERT_EQ(std::system(("/usr/bin/python3 '" + py + "' '" + dir + "/empty.h5'").c_str()), 0);
  msg = messageOf<FormatError>([&] { readHdf5(dir + "/empty.h5"); });
  EXPECT_NE(msg.find("dataset 's_a': shape (36, 1048576) declares 150994944 bytes but the file holds 0"),
            std::string::npos)
      << msg;
}

TEST(FeatureStore, Hdf5FileLooksRightToH5py) {
  if (!havePython("h5py"))
    GTEST_SKIP() << "h5py not available to /usr/bin/python3: h5py layout check skipped";
  const std::string dir = freshDir("fs_h5py");
  const FeatureStore s = sampleStore(8);
  writeHdf5(s, dir + "/f32.h5", Precision::Float32);
  writeHdf5(s, dir + "/f16.h5", Precision::Float16);
  const std::string py = dir + "/check.py";
  writeFileAtomic(py,
                  "import sys, h5py\n"
                  "for path, dt in ((sys.argv[1], 'float32'), (sys.argv[2], 'float16')):\n"
                  "    with h5py.File(path, 'r') as f:\n"
                  "        keys = sorted(f.keys())\n"
                  "        assert keys == sys.argv[3].split(','), keys\n"
                  "        for k in keys:\n"
                  "            d = f[k]\n"
                  "            assert d.shape == (36, 8), (k, d.shape)\n"
                  "            assert str(d.dtype) == dt, (k, d.dtype)\n"
                  "        x = f['17DRP5sb8fy_10c252c90fa24ef3b698c6f54d984c5c'][0, 1]\n"
                  "        assert abs(float(x) - float(sys.argv[4])) < 1e-3, x\n");
  std::string keys;
  for (const std::string& k : s.keys()) keys += (keys.empty() ? "" : ",") + k;
  const float x = s.get("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c")[1];
  const std::string cmd = "/usr/bin/python3 '" + py + "' '" + dir + "/f32.h5' '" + dir +
                          "/f16.h5' '" + keys + "' " + std::to_string(x);
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

// A full disk (a file-size limit, SIGXFSZ ignored: writes fail with EFBIG) at many points of a
// TSV or HDF5 write, the datasets, attributes, flush and close of HDF5 included: always an
// IoError naming the store, never a file under its name nor a temporary left behind; with
// space back, the same bytes as a store written without a limit.
TEST(FeatureStore, AFullDiskFailsNamingTheStoreAndLeavesNoFile) {
  const std::string dir = freshDir("fs_full_disk");
  FeatureStore s;
  for (int k = 0; k < 12; ++k) s.put(makeVp("scan", "vp" + std::to_string(k), 64, float(k)));
  for (const char* ext : {".tsv", ".h5"}) {
    const std::string ref = dir + "/ref" + ext;
    saveFeatureStore(s, ref);
    const auto full = std::filesystem::file_size(ref);
    for (int eighth = 1; eighth < 8; ++eighth) {
      const std::string out = dir + "/cut" + std::to_string(eighth) + ext;
      std::string what;
      {
        rlimit before{};
        getrlimit(RLIMIT_FSIZE, &before);
        auto* handler = std::signal(SIGXFSZ, SIG_IGN);
        rlimit r = before;
        r.rlim_cur = rlim_t(full * uintmax_t(eighth) / 8);
        ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &r), 0);
        what = messageOf<IoError>([&] { saveFeatureStore(s, out); });
        setrlimit(RLIMIT_FSIZE, &before);
        std::signal(SIGXFSZ, handler);
      }
      EXPECT_EQ(what.rfind(out + ": ", 0), 0u) << ext << " at " << eighth << "/8: " << what;
      EXPECT_FALSE(std::filesystem::exists(out)) << out << " was left under its name";
      saveFeatureStore(s, out);
      EXPECT_TRUE(readFile(out) == readFile(ref)) << out;
    }
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
}

TEST(FeatureStore, UnknownExtensionAndMissingFiles) {
  FeatureStore s = sampleStore(4);
  EXPECT_NE(messageOf<InvalidArgument>([&] { saveFeatureStore(s, "/tmp/x.npy"); }).find(".npy"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([&] { loadFeatureStore("/tmp/x.bin"); }), "no error");
  EXPECT_NE(messageOf<IoError>([&] { readHdf5("/nonexistent/dir/f.h5"); }), "no error");
  const std::string dir = freshDir("fs_not_h5");
  writeFileAtomic(dir + "/x.h5", "not hdf5");
  EXPECT_NE(messageOf<FormatError>([&] { readHdf5(dir + "/x.h5"); }).find("not an HDF5 file"),
            std::string::npos);
}

}  // namespace
}  // namespace justask::features
