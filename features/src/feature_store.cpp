// Feature stores: R2R TSV (base64 float32) and HDF5 ([36, D] per "<scan>_<viewpoint>").
#include "justask/features/feature_store.h"

#include <fcntl.h>
#include <hdf5.h>
#include <immintrin.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/isolate.h"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "feature_store.cpp assumes a little-endian host (the TSV stores little-endian float32)"
#endif

namespace justask::features {
namespace {

constexpr int kViews = kViewsPerViewpoint;



// ---------------------------------------------------------------------------------------
// base64 (standard alphabet, '=' padding, no line breaks)

constexpr char kB64Chars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

struct B64Table {
  unsigned char v[256];
  constexpr B64Table() : v() {
    for (int i = 0; i < 256; ++i) v[i] = 0xFF;
    for (int i = 0; i < 64; ++i) v[static_cast<unsigned char>(kB64Chars[i])] =
        static_cast<unsigned char>(i);
  }
};
constexpr B64Table kB64;

void base64Append(std::string& out, const unsigned char* in, std::size_t n) {
  std::size_t start = out.size();
  out.resize(start + (n + 2) / 3 * 4);
  char* o = &out[start];
  std::size_t i = 0;
  for (; i + 3 <= n; i += 3) {
    std::uint32_t v = (std::uint32_t(in[i]) << 16) | (std::uint32_t(in[i + 1]) << 8) | in[i + 2];
    *o++ = kB64Chars[(v >> 18) & 63];
    *o++ = kB64Chars[(v >> 12) & 63];
    *o++ = kB64Chars[(v >> 6) & 63];
    *o++ = kB64Chars[v & 63];
  }
  if (i < n) {
    std::uint32_t v = std::uint32_t(in[i]) << 16;
    if (i + 1 < n) v |= std::uint32_t(in[i + 1]) << 8;
    *o++ = kB64Chars[(v >> 18) & 63];
    *o++ = kB64Chars[(v >> 12) & 63];
    *o++ = (i + 1 < n) ? kB64Chars[(v >> 6) & 63] : '=';
    *o++ = '=';
  }
}

// Decoded size of a base64 field, or an error message.
bool base64DecodedSize(std::string_view s, std::size_t& size, std::string& error) {
  if (s.empty()) {
    error = "features: empty";
    return false;
  }
  if (s.size() % 4 != 0) {
    error = "features: invalid base64 (length " + std::to_string(s.size()) +
            " is not a multiple of 4)";
    return false;
  }
  std::size_t pad = 0;
  if (s[s.size() - 1] == '=') ++pad;
  if (s[s.size() - 2] == '=') ++pad;
  size = s.size() / 4 * 3 - pad;
  return true;
}

// Decodes s into out (exactly base64DecodedSize bytes). Returns false with a message on bad
// characters or misplaced padding.
bool base64Decode(std::string_view s, unsigned char* out, std::string& error) {
  const std::size_t n = s.size();
  const unsigned char* in = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t full = n - 4;  // the last quantum is handled apart (padding)
  std::size_t i = 0;
  for (; i < full; i += 4) {
    unsigned a = kB64.v[in[i]], b = kB64.v[in[i + 1]], c = kB64.v[in[i + 2]],
             d = kB64.v[in[i + 3]];
    if ((a | b | c | d) & 0x80) break;
    std::uint32_t v = (a << 18) | (b << 12) | (c << 6) | d;
    out[0] = static_cast<unsigned char>(v >> 16);
    out[1] = static_cast<unsigned char>(v >> 8);
    out[2] = static_cast<unsigned char>(v);
    out += 3;
  }
  if (i < full) {
    for (std::size_t k = i; k < i + 4; ++k) {
      if (kB64.v[in[k]] & 0x80) {
        char buf[8];
        unsigned char ch = in[k];
        if (ch >= 0x20 && ch < 0x7F)
          std::snprintf(buf, sizeof buf, "'%c'", ch);
        else
          std::snprintf(buf, sizeof buf, "0x%02X", ch);
        error = std::string("features: invalid base64 character ") + buf + " at offset " +
                std::to_string(k);
        return false;
      }
    }
  }
  // Last quantum: "xxxx", "xxx=" or "xx==".
  unsigned q[4];
  int pad = 0;
  for (int k = 0; k < 4; ++k) {
    unsigned char ch = in[full + k];
    if (ch == '=' && k >= 2) {
      q[k] = 0;
      ++pad;
      continue;
    }
    if (pad > 0 || (kB64.v[ch] & 0x80)) {
      error = std::string("features: invalid base64 ") +
              (ch == '=' || pad > 0 ? "padding" : "character") + " at offset " +
              std::to_string(full + k);
      return false;
    }
    q[k] = kB64.v[ch];
  }
  std::uint32_t v = (q[0] << 18) | (q[1] << 12) | (q[2] << 6) | q[3];
  out[0] = static_cast<unsigned char>(v >> 16);
  if (pad < 2) out[1] = static_cast<unsigned char>(v >> 8);
  if (pad < 1) out[2] = static_cast<unsigned char>(v);
  return true;
}

// ---------------------------------------------------------------------------------------
// TSV

class MappedFile {
 public:
  explicit MappedFile(const std::string& path, int advice = MADV_SEQUENTIAL) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw IoError("cannot open " + path + ": " + std::strerror(errno));
    struct stat st;
    if (::fstat(fd_, &st) != 0) {
      int err = errno;
      ::close(fd_);
      throw IoError("cannot stat " + path + ": " + std::strerror(err));
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
      if (p == MAP_FAILED) {
        int err = errno;
        ::close(fd_);
        throw IoError("cannot map " + path + ": " + std::strerror(err));
      }
      ::madvise(p, size_, advice);
      data_ = static_cast<const char*>(p);
    }
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view view() const { return {data_ ? data_ : "", size_}; }
  std::size_t size() const { return size_; }

 private:
  int fd_ = -1;
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

bool parseInt(std::string_view s, int& out) {
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parseDouble(std::string_view s, double& out) {
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

void appendNumber(std::string& out, double v) {
  char buf[64];
  std::to_chars_result r;
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    r = std::to_chars(buf, buf + sizeof buf, static_cast<long long>(v));
  } else {
    r = std::to_chars(buf, buf + sizeof buf, v);
  }
  out.append(buf, r.ptr);
}

const char* const kColumns[] = {"scanId", "viewpointId", "image_w", "image_h", "vfov",
                                "features"};

// ---------------------------------------------------------------------------------------
// HDF5

// Debian's HDF5 is built without thread safety: one thread at a time in it (and none in it
// while readHdf5 forks its checking child).
std::mutex& hdf5Mutex() {
  static std::mutex m;
  return m;
}

// Silences HDF5's error stack printing for the scope; restores it afterwards.
class QuietHdf5 {
 public:
  QuietHdf5() {
    // No HDF5 clean-up at exit: a file whose close failed (a full disk) stays registered, and
    // HDF5's exit handler closing it again crashes (SIGSEGV in H5F__close_cb, HDF5 1.10), which
    // turned the error's exit status 1 into 139. Every file is closed explicitly before use.
    static const bool noAtexit = H5dont_atexit() >= 0;
    (void)noAtexit;
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// Closes an HDF5 handle with the given function at scope exit.
class H5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~H5Handle() {
    if (id_ >= 0) closer_(id_);
  }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  /// Closes now, for the callers that must know whether it worked (a file's last writes).
  herr_t close() {
    const herr_t r = id_ >= 0 ? closer_(id_) : 0;
    id_ = -1;
    return r;
  }

 private:
  hid_t id_;
  Closer closer_;
};

// IEEE 754 half precision, little-endian (HDF5 1.10 has no predefined half type).
hid_t makeHalfType() {
  hid_t t = H5Tcopy(H5T_IEEE_F32LE);
  if (t < 0) return t;
  if (H5Tset_fields(t, 15, 10, 5, 0, 10) < 0 || H5Tset_size(t, 2) < 0 ||
      H5Tset_ebias(t, 15) < 0) {
    H5Tclose(t);
    return -1;
  }
  return t;
}

// float -> half bits, round to nearest even, with overflow to infinity and subnormals.
std::uint16_t floatToHalf(float f) {
  std::uint32_t x;
  std::memcpy(&x, &f, 4);
  std::uint32_t sign = (x >> 16) & 0x8000u;
  std::uint32_t absx = x & 0x7FFFFFFFu;
  if (absx >= 0x7F800000u) {  // inf or nan
    return static_cast<std::uint16_t>(sign | 0x7C00u | (absx > 0x7F800000u ? 0x200u : 0u));
  }
  if (absx >= 0x477FF000u) return static_cast<std::uint16_t>(sign | 0x7C00u);  // overflow
  if (absx < 0x38800000u) {  // subnormal half or zero
    if (absx < 0x33000000u) return static_cast<std::uint16_t>(sign);  // below half of min
    std::uint32_t mant = (absx & 0x007FFFFFu) | 0x00800000u;
    int shift = 113 - static_cast<int>(absx >> 23) + 13;  // 14 + 13 - (e - 127 + ...)
    std::uint32_t half = mant >> shift;
    std::uint32_t rem = mant & ((1u << shift) - 1u);
    std::uint32_t mid = 1u << (shift - 1);
    if (rem > mid || (rem == mid && (half & 1u))) ++half;
    return static_cast<std::uint16_t>(sign | half);
  }
  std::uint32_t h = ((absx - 0x38000000u) >> 13);
  std::uint32_t rem = absx & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) ++h;
  return static_cast<std::uint16_t>(sign | h);
}

// half bits -> float, exactly (every half is a float): a table of the 65,536 values, made once.
const float* halfTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (std::uint32_t h = 0; h < 65536; ++h) {
      const std::uint32_t sign = (h & 0x8000u) << 16, exp = (h >> 10) & 0x1Fu, mant = h & 0x3FFu;
      float v;
      if (exp == 0) {
        v = std::ldexp(float(mant), -24);  // zero and subnormals
      } else if (exp == 31) {
        v = mant ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
      } else {
        v = std::ldexp(float(mant | 0x400u), int(exp) - 25);
      }
      std::uint32_t bits;
      std::memcpy(&bits, &v, 4);
      bits |= sign;
      std::memcpy(&t[h], &bits, 4);
    }
    return t;
  }();
  return table.data();
}

/// Whether a file type is IEEE half precision (either byte order): read raw and converted here,
/// HDF5's own soft conversion of a user-defined float type being 100 times slower.
bool isIeeeHalf(hid_t t) {
  if (H5Tget_class(t) != H5T_FLOAT || H5Tget_size(t) != 2) return false;
  std::size_t spos = 0, epos = 0, esize = 0, mpos = 0, msize = 0;
  if (H5Tget_fields(t, &spos, &epos, &esize, &mpos, &msize) < 0) return false;
  const H5T_order_t order = H5Tget_order(t);
  return spos == 15 && epos == 10 && esize == 5 && mpos == 0 && msize == 10 && H5Tget_ebias(t) == 15 &&
         H5Tget_norm(t) == H5T_NORM_IMPLIED && (order == H5T_ORDER_LE || order == H5T_ORDER_BE);
}

void writeStringAttr(hid_t obj, const char* name, const std::string& value) {
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1));
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), type.get(), value.empty() ? "" : value.data()) < 0)
    throw IoError(std::string("cannot write HDF5 attribute ") + name);
}

template <typename T>
void writeScalarAttr(hid_t obj, const char* name, hid_t fileType, hid_t memType, T value) {
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(H5Acreate2(obj, name, fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), memType, &value) < 0)
    throw IoError(std::string("cannot write HDF5 attribute ") + name);
}

bool readStringAttr(hid_t obj, const char* name, std::string& out) {
  if (H5Aexists(obj, name) <= 0) return false;
  H5Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) return false;
  H5Handle ftype(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(ftype.get()) != H5T_STRING) return false;
  if (H5Tis_variable_str(ftype.get()) > 0) {
    H5Handle mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mtype.get(), H5T_VARIABLE);
    char* s = nullptr;
    if (H5Aread(attr.get(), mtype.get(), &s) < 0 || !s) return false;
    out = s;
    H5free_memory(s);
    return true;
  }
  std::size_t n = H5Tget_size(ftype.get());
  std::string buf(n + 1, '\0');
  H5Handle mtype(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mtype.get(), n + 1);
  H5Tset_strpad(mtype.get(), H5T_STR_NULLTERM);
  if (H5Aread(attr.get(), mtype.get(), &buf[0]) < 0) return false;
  out.assign(buf.c_str());
  return true;
}

template <typename T>
bool readScalarAttr(hid_t obj, const char* name, hid_t memType, T& out) {
  if (H5Aexists(obj, name) <= 0) return false;
  H5Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) return false;
  H5Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return false;
  T v{};
  if (H5Aread(attr.get(), memType, &v) < 0) return false;
  out = v;
  return true;
}

herr_t collectName(hid_t, const char* name, const H5L_info_t*, void* op) {
  static_cast<std::vector<std::string>*>(op)->emplace_back(name);
  return 0;
}

}  // namespace

// -----------------------------------------------------------------------------------------
// FeatureStore

std::string FeatureStore::key(const std::string& scan, const std::string& viewpoint) {
  return scan + "_" + viewpoint;
}

bool FeatureStore::contains(const std::string& scan, const std::string& viewpoint) const {
  return entries_.count(key(scan, viewpoint)) != 0;
}

const ViewpointFeatures& FeatureStore::entry(const std::string& scan,
                                             const std::string& viewpoint) const {
  auto it = entries_.find(key(scan, viewpoint));
  if (it == entries_.end())
    throw NotFound("feature store has no viewpoint '" + key(scan, viewpoint) + "'");
  return it->second;
}

const float* FeatureStore::get(const std::string& scan, const std::string& viewpoint) const {
  return entry(scan, viewpoint).values();
}

void FeatureStore::put(ViewpointFeatures features) {
  const std::string k = key(features.scan, features.viewpoint);
  const std::size_t n = features.size();
  if (dim_ == 0) {
    if (n == 0 || n % kViews != 0)
      throw InvalidArgument("features of '" + k + "': " + std::to_string(n) +
                            " values, expected 36 x D with D > 0");
    if (n / kViews > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw InvalidArgument("features of '" + k + "': D too large");
    dim_ = static_cast<int>(n / kViews);
  } else if (n != static_cast<std::size_t>(kViews) * static_cast<std::size_t>(dim_)) {
    throw InvalidArgument("features of '" + k + "': " + std::to_string(n) +
                          " values, expected 36 x " + std::to_string(dim_) + " = " +
                          std::to_string(kViews * static_cast<std::size_t>(dim_)) +
                          " (the store's D is " + std::to_string(dim_) + ")");
  }
  auto [it, added] = entries_.try_emplace(k);
  if (!added && it->second.shared && it->second.inFile) --mappedEntries_;
  if (features.shared && features.inFile) ++mappedEntries_;
  it->second = std::move(features);
}

std::vector<std::string> FeatureStore::keys() const {
  std::vector<std::string> out;
  out.reserve(entries_.size());
  for (const auto& kv : entries_) out.push_back(kv.first);
  return out;  // std::map keeps them sorted
}

// -----------------------------------------------------------------------------------------
// TSV

namespace {

/// Decodes one non-empty TSV row (without its line ending). `expectedBytes` 0 = any D.
ViewpointFeatures decodeTsvRow(const std::string& path, std::string_view line, std::size_t lineNo,
                               std::size_t expectedBytes) {
  const std::string where = "line " + std::to_string(lineNo);
  std::string error;
  std::string_view cols[6];
  std::size_t ncols = 0, start = 0;
  while (true) {
    std::size_t tab = line.find('\t', start);
    std::string_view col = line.substr(start, tab == std::string_view::npos ? std::string_view::npos : tab - start);
    if (ncols < 6) cols[ncols] = col;
    ++ncols;
    if (tab == std::string_view::npos) break;
    start = tab + 1;
  }
  if (ncols != 6)
    throw FormatError(path, where,
                      "expected 6 tab-separated columns (scanId, viewpointId, image_w, "
                      "image_h, vfov, features), found " + std::to_string(ncols));
  ViewpointFeatures vf;
  for (int c = 0; c < 2; ++c)
    if (cols[c].empty()) throw FormatError(path, where, std::string(kColumns[c]) + ": empty");
  vf.scan.assign(cols[0]);
  vf.viewpoint.assign(cols[1]);
  if (!parseInt(cols[2], vf.imageW))
    throw FormatError(path, where, "image_w: not an integer: '" + std::string(cols[2]) + "'");
  if (!parseInt(cols[3], vf.imageH))
    throw FormatError(path, where, "image_h: not an integer: '" + std::string(cols[3]) + "'");
  if (!parseDouble(cols[4], vf.vfov))
    throw FormatError(path, where, "vfov: not a number: '" + std::string(cols[4]) + "'");

  std::size_t bytes = 0;
  if (!base64DecodedSize(cols[5], bytes, error)) throw FormatError(path, where, error);
  if (expectedBytes == 0) {
    if (bytes % (4 * kViews) != 0)
      throw FormatError(path, where,
                        "features: " + std::to_string(bytes) + " bytes, not 36 x D float32 (a multiple of 144)");
  } else if (bytes != expectedBytes) {
    throw FormatError(path, where,
                      "features: " + std::to_string(bytes) + " bytes, expected 36 x " +
                          std::to_string(expectedBytes / 4 / kViews) + " float32 = " + std::to_string(expectedBytes) +
                          " bytes (D from the first row)");
  }
  vf.data.resize(bytes / 4);
  if (!base64Decode(cols[5], reinterpret_cast<unsigned char*>(vf.data.data()), error))
    throw FormatError(path, where, error);
  return vf;
}

}  // namespace

FeatureStore readTsv(const std::string& path) {
  MappedFile file(path);
  std::string_view text = file.view();
  // 1. Split into rows (blank lines tolerated, e.g. a trailing one).
  struct Row {
    std::string_view line;
    std::size_t lineNo;
  };
  std::vector<Row> rows;
  std::size_t pos = 0, lineNo = 0;
  while (pos < text.size()) {
    ++lineNo;
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty()) rows.push_back({line, lineNo});
  }
  FeatureStore store;
  if (rows.empty()) return store;
  // 2. Decode: the first row fixes D, the rest in parallel; the first bad row (in file order)
  // is the one reported.
  std::vector<ViewpointFeatures> decoded(rows.size());
  decoded[0] = decodeTsvRow(path, rows[0].line, rows[0].lineNo, 0);
  const std::size_t expectedBytes = decoded[0].data.size() * sizeof(float);
  std::vector<std::exception_ptr> errors(rows.size());
  const std::size_t threads =
      std::max<std::size_t>(1, std::min<std::size_t>(std::thread::hardware_concurrency(), rows.size() / 64));
  std::atomic<std::size_t> next{1};
  auto work = [&] {
    while (true) {
      const std::size_t first = next.fetch_add(32);
      if (first >= rows.size()) return;
      for (std::size_t i = first; i < std::min(rows.size(), first + 32); ++i) {
        try {
          decoded[i] = decodeTsvRow(path, rows[i].line, rows[i].lineNo, expectedBytes);
        } catch (...) {
          errors[i] = std::current_exception();
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (errors[i]) std::rethrow_exception(errors[i]);
    const ViewpointFeatures& vf = decoded[i];
    if (store.contains(vf.scan, vf.viewpoint))
      throw FormatError(path, "line " + std::to_string(rows[i].lineNo),
                        "duplicate viewpoint '" + FeatureStore::key(vf.scan, vf.viewpoint) + "'");
    store.put(std::move(decoded[i]));
  }
  return store;
}

void writeTsv(const FeatureStore& store, const std::string& path) {
  // Streamed row by row (R2R-sized stores are gigabytes), under a temporary name.
  AtomicFile file(path);
  std::string row;
  for (const auto& kv : store.entries()) {
    const ViewpointFeatures& vf = kv.second;
    row.clear();
    row += vf.scan;
    row += '\t';
    row += vf.viewpoint;
    row += '\t';
    appendNumber(row, vf.imageW);
    row += '\t';
    appendNumber(row, vf.imageH);
    row += '\t';
    appendNumber(row, vf.vfov);
    row += '\t';
    base64Append(row, reinterpret_cast<const unsigned char*>(vf.values()), vf.size() * sizeof(float));
    row += "\r\n";
    file.write(row.data(), row.size());
  }
  file.commit();
}

// -----------------------------------------------------------------------------------------
// HDF5

namespace {
/// Bounds on what an HDF5 dataset may declare before it is read: floats per view (a CNN
/// feature is at most a few thousand), and how much smaller than its values its stored
/// (possibly compressed) bytes may be.
constexpr hsize_t kMaxHdf5FeatureDim = hsize_t(1) << 20;
constexpr hsize_t kMaxHdf5Compression = 64;
}  // namespace

namespace {
/// Where a dataset's values lie in its file when they can be read there (contiguous, no filters,
/// no external files, allocated, as many bytes as declared); HADDR_UNDEF otherwise.
haddr_t inPlaceOffset(hid_t ds, hsize_t bytes) {
  H5Handle dcpl(H5Dget_create_plist(ds), H5Pclose);
  if (!dcpl.ok() || H5Pget_layout(dcpl.get()) != H5D_CONTIGUOUS || H5Pget_nfilters(dcpl.get()) != 0 ||
      H5Pget_external_count(dcpl.get()) != 0)
    return HADDR_UNDEF;
  if (H5Dget_storage_size(ds) != bytes) return HADDR_UNDEF;
  return H5Dget_offset(ds);
}

/// Anonymous memory for many entries' values, in huge pages where the system gives them (a
/// page fault per 4 KiB costs more than converting the values in it on a virtual machine).
class ValueBuffer {
 public:
  explicit ValueBuffer(std::size_t floats) : bytes_(std::max<std::size_t>(floats, 1) * sizeof(float)) {
    void* p = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw IoError("cannot take " + std::to_string(bytes_) + " bytes for feature values");
    ::madvise(p, bytes_, MADV_HUGEPAGE);
    data_ = static_cast<float*>(p);
  }
  ~ValueBuffer() { ::munmap(data_, bytes_); }
  ValueBuffer(const ValueBuffer&) = delete;
  ValueBuffer& operator=(const ValueBuffer&) = delete;
  float* data() { return data_; }

 private:
  std::size_t bytes_;
  float* data_ = nullptr;
};

__attribute__((target("avx,f16c"))) void halvesToFloatsF16c(const std::uint16_t* in, float* out, std::size_t n) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8)
    _mm256_storeu_ps(out + i, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i))));
  for (; i < n; ++i) out[i] = _cvtsh_ss(in[i]);
}

/// Little-endian half bits -> floats, exactly: the CPU's F16C conversion where it has one, else
/// the table.
void halvesToFloats(const std::uint16_t* in, float* out, std::size_t n) {
  static const bool f16c = __builtin_cpu_supports("f16c") && __builtin_cpu_supports("avx");
  if (f16c) return halvesToFloatsF16c(in, out, n);
  const float* table = halfTable();
  for (std::size_t i = 0; i < n; ++i) out[i] = table[in[i]];
}

/// IEEE half values of contiguous datasets (at byte offsets of `path`), read in large blocks
/// and converted into one buffer that `store` keeps; each entry then added to the store.
template <typename Half>
void convertHalves(const std::string& path, std::vector<Half>& halves, std::size_t count, FeatureStore& store) {
  auto buffer = std::make_shared<ValueBuffer>(halves.size() * count);
  store.keepAlive(buffer);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot open " + path + ": " + std::strerror(errno));
  std::vector<std::uint16_t> raw(count);
  float* out = buffer->data();
  try {
    for (Half& h : halves) {
      std::size_t done = 0;
      char* dst = reinterpret_cast<char*>(raw.data());
      while (done < count * 2) {
        const ssize_t n = ::pread(fd, dst + done, count * 2 - done, off_t(h.at + done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0)
          throw IoError(path + ": cannot read the float16 values of '" + FeatureStore::key(h.vf.scan, h.vf.viewpoint) +
                        "'" + (n < 0 ? std::string(": ") + std::strerror(errno) : std::string(" (file ends)")));
        done += std::size_t(n);
      }
      if (h.swap)
        for (auto& v : raw) v = std::uint16_t((v >> 8) | (v << 8));
      halvesToFloats(raw.data(), out, count);
      h.vf.shared = out;
      h.vf.sharedCount = count;
      store.put(std::move(h.vf));
      out += count;
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
}

// values=false: the structure only (names, shapes, types, attributes), no values read.
FeatureStore readHdf5Direct(const std::string& path, bool values) {
  QuietHdf5 quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) throw FormatError(path, "file", "not an HDF5 file");
  H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw IoError("cannot open HDF5 file " + path);

  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(file.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collectName, &names) < 0)
    throw FormatError(path, "/", "cannot list the root group");

  FeatureStore store;
  hsize_t dim = 0;
  std::shared_ptr<MappedFile> mapping;  // made at the first float32 dataset used in place
  const std::uintmax_t fileSize = values ? std::filesystem::file_size(path) : 0;
  struct Half {
    ViewpointFeatures vf;
    haddr_t at;
    bool swap;
  };
  std::vector<Half> halves;
  for (const std::string& name : names) {
    const std::string where = "dataset '" + name + "'";
    H5Handle obj(H5Oopen(file.get(), name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj.ok()) throw FormatError(path, where, "cannot open");
    if (H5Iget_type(obj.get()) != H5I_DATASET) continue;  // groups etc. are not keys
    const hid_t ds = obj.get();
    H5Handle space(H5Dget_space(ds), H5Sclose);
    int rank = H5Sget_simple_extent_ndims(space.get());
    hsize_t dims[H5S_MAX_RANK] = {};
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    std::string shape = "(";
    for (int r = 0; r < rank; ++r) shape += (r ? ", " : "") + std::to_string(dims[r]);
    shape += rank == 1 ? ",)" : ")";
    if (rank != 2 || dims[0] != static_cast<hsize_t>(kViews) || dims[1] == 0)
      throw FormatError(path, where, "shape " + shape + ", expected (36, D)");
    if (dim == 0) {
      dim = dims[1];
    } else if (dims[1] != dim) {
      throw FormatError(path, where,
                        "shape " + shape + ", expected (36, " + std::to_string(dim) +
                            ") like the other datasets");
    }
    H5Handle ftype(H5Dget_type(ds), H5Tclose);
    if (H5Tget_class(ftype.get()) != H5T_FLOAT)
      throw FormatError(path, where, "not a floating-point dataset");
    // Declared sizes are checked before memory is taken: a small file may declare any shape.
    if (dims[1] > kMaxHdf5FeatureDim)
      throw FormatError(path, where, "shape " + shape + ": feature size over " + std::to_string(kMaxHdf5FeatureDim));
    const hsize_t declared = dims[0] * dims[1] * H5Tget_size(ftype.get());
    const hsize_t stored = H5Dget_storage_size(ds);
    if (stored * kMaxHdf5Compression < declared)
      throw FormatError(path, where,
                        "shape " + shape + " declares " + std::to_string(declared) + " bytes but the file holds " +
                            std::to_string(stored));

    ViewpointFeatures vf;
    std::string scan, viewpoint;
    if (readStringAttr(ds, "scan", scan) && readStringAttr(ds, "viewpoint", viewpoint) &&
        FeatureStore::key(scan, viewpoint) == name) {
      vf.scan = scan;
      vf.viewpoint = viewpoint;
    } else {
      // Matterport viewpoint ids are hex hashes: split at the last '_'.
      std::size_t us = name.rfind('_');
      if (us == std::string::npos || us == 0 || us + 1 == name.size())
        throw FormatError(path, where, "name is not '<scan>_<viewpoint>'");
      vf.scan = name.substr(0, us);
      vf.viewpoint = name.substr(us + 1);
    }
    readScalarAttr(ds, "image_w", H5T_NATIVE_INT, vf.imageW);
    readScalarAttr(ds, "image_h", H5T_NATIVE_INT, vf.imageH);
    readScalarAttr(ds, "vfov", H5T_NATIVE_DOUBLE, vf.vfov);
    if (!values) continue;
    const std::size_t count = static_cast<std::size_t>(kViews) * dim;
    // Float32 (little-endian, aligned) is used where it lies in the mapped file; IEEE half is
    // converted from there (HDF5's soft conversion of it is a hundred times slower); anything
    // else is read by HDF5.
    const bool f32 = H5Tequal(ftype.get(), H5T_IEEE_F32LE) > 0, half = !f32 && isIeeeHalf(ftype.get());
    const haddr_t at = f32 || half ? inPlaceOffset(ds, declared) : HADDR_UNDEF;
    if (at != HADDR_UNDEF && at + declared > fileSize)
      throw FormatError(path, where, "values beyond the end of the file");
    if (at != HADDR_UNDEF && f32 && at % alignof(float) == 0) {
      if (!mapping) {  // only float32 is used in place; halves are read in blocks below
        mapping = std::make_shared<MappedFile>(path, MADV_NORMAL);
        store.keepAlive(mapping);
      }
      vf.shared = reinterpret_cast<const float*>(mapping->view().data() + at);
      vf.sharedCount = count;
      vf.inFile = true;
    } else if (at != HADDR_UNDEF && half) {
      halves.push_back({std::move(vf), at, H5Tget_order(ftype.get()) == H5T_ORDER_BE});
      continue;  // converted below, into one buffer for all
    } else {
      vf.data.resize(count);
      if (H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, vf.data.data()) < 0)
        throw FormatError(path, where, "cannot read the values as float32");
    }
    store.put(std::move(vf));
  }
  if (!halves.empty()) convertHalves(path, halves, static_cast<std::size_t>(kViews) * dim, store);
  return store;
}
}  // namespace

FeatureStore readHdf5(const std::string& path) {
  requireRegularFile(path);
  {
    std::FILE* probe = std::fopen(path.c_str(), "rb");
    if (!probe) throw IoError("cannot open " + path + ": " + std::strerror(errno));
    std::fclose(probe);
  }
  // HDF5 1.10 trusts a file's object headers (malformed ones crash it in H5Literate and
  // H5Aexists: fuzz/regressions/hdf5/): the structure is read once in a child process
  // first, and only a file whose structure read there cleanly is read here.
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  runIsolated(path, "the HDF5 library", [&] { (void)readHdf5Direct(path, false); });
  return readHdf5Direct(path, true);
}

void writeHdf5(const FeatureStore& store, const std::string& path, Precision precision) {
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  QuietHdf5 quiet;
  AtomicFile atomic(path);
  const std::string& tmp = atomic.tempPath();
  {
    // Values at multiples of 64 bytes (metadata as it comes): a float32 store is used in place
    // by readHdf5 (memory-mapped), which needs its floats aligned.
    H5Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!fapl.ok() || H5Pset_alignment(fapl.get(), 512, 64) < 0) throw IoError("cannot make the HDF5 file properties");
    H5Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
    if (!file.ok()) throw IoError(path + ": cannot create the HDF5 file " + tmp);
    H5Handle half(precision == Precision::Float16 ? makeHalfType() : H5Tcopy(H5T_IEEE_F32LE),
                  H5Tclose);
    if (!half.ok()) throw IoError("cannot make the HDF5 data type");
    const hsize_t dims[2] = {static_cast<hsize_t>(kViews), static_cast<hsize_t>(store.dim())};
    H5Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
    // No modification times in the object headers: the same store gives the same bytes.
    H5Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    if (!dcpl.ok() || H5Pset_obj_track_times(dcpl.get(), 0) < 0) throw IoError("cannot make the HDF5 dataset properties");
    std::vector<std::uint16_t> halves;
    for (const auto& kv : store.entries()) {
      const ViewpointFeatures& vf = kv.second;
      H5Handle ds(H5Dcreate2(file.get(), kv.first.c_str(), half.get(), space.get(), H5P_DEFAULT,
                             dcpl.get(), H5P_DEFAULT),
                  H5Dclose);
      if (!ds.ok()) throw IoError(path + ": cannot create dataset '" + kv.first + "'");
      herr_t st;
      if (precision == Precision::Float16) {
        halves.resize(vf.size());
        const float* v = vf.values();
        for (std::size_t i = 0; i < vf.size(); ++i) halves[i] = floatToHalf(v[i]);
        st = H5Dwrite(ds.get(), half.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, halves.data());
      } else {
        st = H5Dwrite(ds.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, vf.values());
      }
      if (st < 0) throw IoError(path + ": cannot write dataset '" + kv.first + "'");
      try {
        writeStringAttr(ds.get(), "scan", vf.scan);
        writeStringAttr(ds.get(), "viewpoint", vf.viewpoint);
        writeScalarAttr(ds.get(), "image_w", H5T_STD_I32LE, H5T_NATIVE_INT, vf.imageW);
        writeScalarAttr(ds.get(), "image_h", H5T_STD_I32LE, H5T_NATIVE_INT, vf.imageH);
        writeScalarAttr(ds.get(), "vfov", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vf.vfov);
      } catch (const IoError& e) {
        throw IoError(path + ": dataset '" + kv.first + "': " + e.what());
      }
      if (ds.close() < 0) throw IoError(path + ": cannot write dataset '" + kv.first + "'");
    }
    // The last metadata reaches the file in flush and close: either failing (a full disk) is an
    // error, so a short file is never renamed into place.
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) throw IoError(path + ": cannot flush the HDF5 file");
    if (file.close() < 0) throw IoError(path + ": cannot close the HDF5 file");
  }
  atomic.commit();
}

// -----------------------------------------------------------------------------------------
// By extension

FeatureStore loadFeatureStore(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".tsv") return readTsv(path);
  if (ext == ".h5" || ext == ".hdf5") return readHdf5(path);
  throw InvalidArgument("feature store " + path +
                        ": unknown extension '" + ext + "' (expected .tsv, .h5 or .hdf5)");
}

void saveFeatureStore(const FeatureStore& store, const std::string& path, Precision precision) {
  const std::string ext = lowerExtension(path);
  if (ext == ".tsv") return writeTsv(store, path);
  if (ext == ".h5" || ext == ".hdf5") return writeHdf5(store, path, precision);
  throw InvalidArgument("feature store " + path +
                        ": unknown extension '" + ext + "' (expected .tsv, .h5 or .hdf5)");
}

}  // namespace justask::features
