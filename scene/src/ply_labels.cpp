#include "ply_labels.h"

#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "justask/core/error.h"
#include "justask/core/file_util.h"

namespace justask::scene::detail {

namespace {

constexpr double kMaxFaceVertices = 1024;

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  bool isList = false;
  PlyType countType = PlyType::UInt8;  ///< lists only
  PlyType type = PlyType::Float32;     ///< the value (or list item) type
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
};

bool parseType(const std::string& s, PlyType& t) {
  static const struct {
    const char* name;
    PlyType type;
  } kTypes[] = {{"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
                {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
                {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
                {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
                {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
                {"float64", PlyType::Float64}};
  for (const auto& k : kTypes) {
    if (s == k.name) {
      t = k.type;
      return true;
    }
  }
  return false;
}

size_t typeSize(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 4;
}

/// Buffered reads of the binary body (a face list has millions of small values).
class ChunkReader {
 public:
  explicit ChunkReader(std::istream& in) : in_(in), buf_(size_t(1) << 20) {}

  bool read(void* dst, size_t n) {
    char* out = static_cast<char*>(dst);
    while (n > 0) {
      if (pos_ == end_ && !refill()) return false;
      const size_t k = std::min(n, end_ - pos_);
      std::memcpy(out, buf_.data() + pos_, k);
      pos_ += k;
      out += k;
      n -= k;
    }
    return true;
  }

  bool skip(size_t n) {
    const size_t inBuffer = std::min(n, end_ - pos_);
    pos_ += inBuffer;
    n -= inBuffer;
    if (n == 0) return true;
    in_.seekg(std::streamoff(n), std::ios::cur);
    if (!in_) return false;
    // seekg past the end succeeds silently; check that the bytes are really there.
    const std::streampos here = in_.tellg();
    in_.seekg(0, std::ios::end);
    const std::streampos fileEnd = in_.tellg();
    if (here > fileEnd) return false;
    in_.seekg(here);
    return bool(in_);
  }

 private:
  bool refill() {
    in_.read(buf_.data(), std::streamsize(buf_.size()));
    pos_ = 0;
    end_ = size_t(in_.gcount());
    if (end_ == 0) return false;
    in_.clear();
    return true;
  }

  std::istream& in_;
  std::vector<char> buf_;
  size_t pos_ = 0, end_ = 0;
};

/// Reads one binary value of type `t` as a double (exact for every integer type).
bool readBinary(ChunkReader& r, PlyType t, bool bigEndian, double& v) {
  unsigned char b[8];
  const size_t n = typeSize(t);
  if (!r.read(b, n)) return false;
  if (bigEndian) {
    for (size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
  }
  switch (t) {
    case PlyType::Int8: {
      int8_t x;
      std::memcpy(&x, b, 1);
      v = x;
      break;
    }
    case PlyType::UInt8:
      v = b[0];
      break;
    case PlyType::Int16: {
      int16_t x;
      std::memcpy(&x, b, 2);
      v = x;
      break;
    }
    case PlyType::UInt16: {
      uint16_t x;
      std::memcpy(&x, b, 2);
      v = x;
      break;
    }
    case PlyType::Int32: {
      int32_t x;
      std::memcpy(&x, b, 4);
      v = x;
      break;
    }
    case PlyType::UInt32: {
      uint32_t x;
      std::memcpy(&x, b, 4);
      v = x;
      break;
    }
    case PlyType::Float32: {
      float x;
      std::memcpy(&x, b, 4);
      v = x;
      break;
    }
    case PlyType::Float64:
      std::memcpy(&v, b, 8);
      break;
  }
  return true;
}

bool readAscii(std::istream& in, double& v) {
  std::string tok;
  if (!(in >> tok)) return false;
  char* end = nullptr;
  v = std::strtod(tok.c_str(), &end);
  return end != tok.c_str() && *end == '\0';
}

int toLabel(double v) {
  if (!std::isfinite(v)) return -1;
  const double r = std::round(v);
  if (r < double(std::numeric_limits<int>::min()) || r > double(std::numeric_limits<int>::max())) return -1;
  return int(r);
}

}  // namespace

size_t PlyFaceLabels::triangleCount() const {
  size_t n = 0;
  for (uint32_t k : faceVertexCounts) n += k >= 3 ? k - 2 : 0;
  return n;
}

PlyFaceLabels readPlyFaceLabels(const std::string& path) {
  requireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading: " + std::strerror(errno));

  // --- header ---
  PlyFormat format = PlyFormat::Ascii;
  bool haveFormat = false;
  std::vector<PlyElement> elements;
  std::string line;
  int lineNo = 0;
  bool ended = false;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = "header line " + std::to_string(lineNo);
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (lineNo == 1) {
      if (key != "ply") throw FormatError(path, where, "not a PLY file (expected 'ply', got '" + line + "')");
      continue;
    }
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    // Every other line exactly as the PLY grammar has it: printable ASCII words, nothing after
    // the last one. assimp's own header reader splits lines otherwise (a tab, a stray byte or
    // an extra word can make it read a vertex property as a list and run off its buffer: a
    // fuzzed crash, fuzz/regressions/ply/), so what it reads must be what was checked here.
    for (const char c : line) {
      if ((c < 0x20 || c > 0x7e) && c != '\t')
        throw FormatError(path, where, "a byte that is not printable ASCII in a header line");
    }
    auto nothingAfter = [&](const std::string& what) {
      std::string extra;
      if (ls >> extra) throw FormatError(path, where, "unexpected '" + extra + "' after " + what);
    };
    auto plainName = [&](const std::string& name, const std::string& what) {
      for (const char c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.')
          throw FormatError(path, where, what + " '" + name + "' has characters other than letters, digits, _ - .");
      }
    };
    if (key == "format") {
      std::string f, version;
      ls >> f >> version;
      if (f == "ascii") {
        format = PlyFormat::Ascii;
      } else if (f == "binary_little_endian") {
        format = PlyFormat::BinaryLittleEndian;
      } else if (f == "binary_big_endian") {
        format = PlyFormat::BinaryBigEndian;
      } else {
        throw FormatError(path, where, "unknown format '" + f +
                                           "' (expected ascii, binary_little_endian or binary_big_endian)");
      }
      nothingAfter("the format");
      haveFormat = true;
    } else if (key == "element") {
      PlyElement e;
      long long count = -1;
      ls >> e.name >> count;
      if (e.name.empty() || !ls || count < 0) throw FormatError(path, where, "expected 'element <name> <count>'");
      plainName(e.name, "element name");
      nothingAfter("the element's count");
      e.count = size_t(count);
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) throw FormatError(path, where, "property before any element");
      PlyProperty p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.isList = true;
        if (!parseType(ct, p.countType) || !parseType(it, p.type) || p.name.empty()) {
          throw FormatError(path, where, "expected 'property list <count type> <item type> <name>'");
        }
      } else {
        ls >> p.name;
        if (!parseType(t, p.type) || p.name.empty()) {
          throw FormatError(path, where, "expected 'property <type> <name>' with a PLY type, got '" + line + "'");
        }
      }
      plainName(p.name, "property name");
      nothingAfter("the property's name");
      elements.back().properties.push_back(std::move(p));
    } else if (key == "end_header") {
      nothingAfter("end_header");
      ended = true;
      break;
    } else {
      throw FormatError(path, where, "unknown header keyword '" + key + "'");
    }
  }
  if (lineNo == 0) throw FormatError(path, "header", "empty file");
  if (!ended) throw FormatError(path, "header", "no 'end_header' line");
  if (!haveFormat) throw FormatError(path, "header", "no 'format' line");

  PlyFaceLabels out;
  const PlyElement* face = nullptr;
  size_t faceElement = 0;
  for (size_t e = 0; e < elements.size(); ++e) {
    if (elements[e].name == "vertex") out.vertexCount = elements[e].count;
    if (elements[e].name == "face" && !face) {
      face = &elements[e];
      faceElement = e;
    }
  }
  if (!face) return out;
  out.faceCount = face->count;

  int listProp = -1, matProp = -1, segProp = -1, catProp = -1;
  for (size_t p = 0; p < face->properties.size(); ++p) {
    const PlyProperty& prop = face->properties[p];
    if (prop.isList && (prop.name == "vertex_indices" || prop.name == "vertex_index")) listProp = int(p);
    if (!prop.isList && prop.name == "material_id") matProp = int(p);
    if (!prop.isList && prop.name == "segment_id") segProp = int(p);
    if (!prop.isList && prop.name == "category_id") catProp = int(p);
  }
  if (listProp < 0) throw FormatError(path, "header", "face element has no 'vertex_indices' list property");
  // Declared counts against the bytes there are, before anything is allocated: a face takes
  // at least 4 bytes in binary (count + 3 one-byte indices) and 6 characters in ASCII.
  {
    std::error_code ec;
    const uintmax_t fileSize = std::filesystem::file_size(path, ec);
    const size_t minFaceBytes = format == PlyFormat::Ascii ? 6 : 4;
    if (!ec && face->count > fileSize / minFaceBytes) {
      throw FormatError(path, "header", "element 'face' declares " + std::to_string(face->count) +
                                            " faces, more than a file of " + std::to_string(fileSize) +
                                            " bytes can hold");
    }
    size_t minVertexBytes = 0;
    for (const auto& el : elements) {
      if (el.name != "vertex") continue;
      for (const auto& p : el.properties) minVertexBytes += format == PlyFormat::Ascii ? 2 : typeSize(p.type);
    }
    if (!ec && minVertexBytes > 0 && out.vertexCount > fileSize / minVertexBytes) {
      throw FormatError(path, "header", "element 'vertex' declares " + std::to_string(out.vertexCount) +
                                            " vertices, more than a file of " + std::to_string(fileSize) +
                                            " bytes can hold");
    }
  }

  // --- body: skip the elements before the faces, then read the face list ---
  const bool bigEndian = format == PlyFormat::BinaryBigEndian;
  ChunkReader reader(in);
  for (size_t e = 0; e < faceElement; ++e) {
    const PlyElement& el = elements[e];
    const std::string where = "element '" + el.name + "'";
    bool allScalar = true;
    size_t stride = 0;
    for (const auto& p : el.properties) {
      allScalar = allScalar && !p.isList;
      stride += typeSize(p.type);
    }
    if (format == PlyFormat::Ascii) {
      double v = 0;
      for (size_t i = 0; i < el.count; ++i) {
        for (const auto& p : el.properties) {
          if (!readAscii(in, v)) throw FormatError(path, where + " " + std::to_string(i), "missing or bad value");
          if (p.isList) {
            const double n = v;
            for (long long k = 0; k < (long long)n; ++k) {
              if (!readAscii(in, v)) throw FormatError(path, where + " " + std::to_string(i), "missing or bad value");
            }
          }
        }
      }
    } else if (allScalar) {
      if (!reader.skip(el.count * stride)) throw FormatError(path, where, "unexpected end of file");
    } else {
      double v = 0;
      for (size_t i = 0; i < el.count; ++i) {
        for (const auto& p : el.properties) {
          if (p.isList) {
            if (!readBinary(reader, p.countType, bigEndian, v) || v < 0 || !reader.skip(size_t(v) * typeSize(p.type))) {
              throw FormatError(path, where + " " + std::to_string(i), "unexpected end of file");
            }
          } else if (!reader.skip(typeSize(p.type))) {
            throw FormatError(path, where + " " + std::to_string(i), "unexpected end of file");
          }
        }
      }
    }
  }

  out.faceVertexCounts.resize(face->count);
  if (matProp >= 0) out.materialId.resize(face->count);
  if (segProp >= 0) out.segmentId.resize(face->count);
  if (catProp >= 0) out.categoryId.resize(face->count);
  for (size_t i = 0; i < face->count; ++i) {
    for (size_t p = 0; p < face->properties.size(); ++p) {
      const PlyProperty& prop = face->properties[p];
      double v = 0;
      bool ok = true;
      if (prop.isList) {
        ok = format == PlyFormat::Ascii ? readAscii(in, v) : readBinary(reader, prop.countType, bigEndian, v);
        const bool indices = int(p) == listProp;
        // The checks assimp's PLY reader and triangulation trust: 3 to kMaxFaceVertices
        // vertices per face, every index a vertex of the file.
        if (ok && (v < 0 || v > 1e6 || (indices && (v < 3 || v > kMaxFaceVertices)))) {
          throw FormatError(path, "face " + std::to_string(i),
                            "bad vertex count " + std::to_string(v) + " (faces have 3 to " +
                                std::to_string(kMaxFaceVertices) + " vertices)");
        }
        const size_t n = ok ? size_t(v) : 0;
        if (indices) out.faceVertexCounts[i] = uint32_t(n);
        for (size_t k = 0; ok && k < n; ++k) {
          if (!indices && format != PlyFormat::Ascii) {
            ok = reader.skip((n - k) * typeSize(prop.type));
            break;
          }
          ok = format == PlyFormat::Ascii ? readAscii(in, v) : readBinary(reader, prop.type, bigEndian, v);
          if (ok && indices && !(v >= 0 && v < double(out.vertexCount) && v == std::floor(v))) {
            throw FormatError(path, "face " + std::to_string(i),
                              "vertex index " + std::to_string(v) + " is not one of the " +
                                  std::to_string(out.vertexCount) + " vertices");
          }
        }
      } else {
        ok = format == PlyFormat::Ascii ? readAscii(in, v) : readBinary(reader, prop.type, bigEndian, v);
        if (int(p) == matProp) out.materialId[i] = toLabel(v);
        if (int(p) == segProp) out.segmentId[i] = toLabel(v);
        if (int(p) == catProp) out.categoryId[i] = toLabel(v);
      }
      if (!ok) {
        throw FormatError(path, "face " + std::to_string(i),
                          format == PlyFormat::Ascii ? "missing or bad value" : "unexpected end of file");
      }
    }
  }
  return out;
}

}  // namespace justask::scene::detail
