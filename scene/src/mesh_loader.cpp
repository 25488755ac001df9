#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <unordered_map>

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/scene/house_file.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/semantic_json.h"
#include "ply_labels.h"

namespace justask::scene {

namespace fs = std::filesystem;

namespace {

std::string supportedList() {
  std::string s;
  for (const auto& e : supportedMeshExtensions()) s += (s.empty() ? "" : " ") + e;
  return s;
}

/// An 8-bit BGR / BGRA / grey OpenCV image as an RGB Texture.
std::shared_ptr<const Texture> toTexture(const cv::Mat& img, const std::string& name) {
  cv::Mat rgb;
  if (img.channels() == 1) {
    cv::cvtColor(img, rgb, cv::COLOR_GRAY2RGB);
  } else if (img.channels() == 4) {
    cv::cvtColor(img, rgb, cv::COLOR_BGRA2RGB);
  } else {
    cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  }
  if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U);
  auto t = std::make_shared<Texture>();
  t->name = name;
  t->width = rgb.cols;
  t->height = rgb.rows;
  t->rgb.resize(size_t(rgb.cols) * size_t(rgb.rows) * 3);
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* row = rgb.ptr<uint8_t>(y);
    std::copy(row, row + size_t(rgb.cols) * 3, t->rgb.begin() + std::ptrdiff_t(size_t(y) * size_t(rgb.cols) * 3));
  }
  return t;
}

constexpr int kImreadFlags = cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION;

/// Decodes each distinct texture (file or embedded image) once and hands out its index in
/// Scene::textures; warns once per texture that cannot be found or decoded.
class TextureCache {
 public:
  TextureCache(Scene& scene, const aiScene& ai, const std::string& meshPath)
      : scene_(scene), ai_(ai), meshPath_(meshPath), dir_(fs::path(meshPath).parent_path()) {}

  /// Index into Scene::textures, or -1 (warned) when the texture is unusable.
  int get(const std::string& ref) {
    if (ref.empty()) return -1;
    if (const aiTexture* t = ai_.GetEmbeddedTexture(ref.c_str())) return embedded(*t, ref);
    if (ref[0] == '*') {
      warn(ref, "is not among the file's embedded textures");
      return -1;
    }
    return file(ref);
  }

 private:
  int embedded(const aiTexture& t, const std::string& ref) {
    const std::string key = "embedded:" + std::to_string(reinterpret_cast<uintptr_t>(&t));
    if (auto it = byKey_.find(key); it != byKey_.end()) return it->second;
    const std::string name = t.mFilename.length > 0 ? std::string(t.mFilename.C_Str()) : ref;
    std::shared_ptr<const Texture> tex;
    if (t.mHeight == 0) {
      // Compressed (PNG, JPEG ...): mWidth bytes.
      const cv::Mat bytes(1, int(t.mWidth), CV_8UC1, const_cast<aiTexel*>(t.pcData));
      const cv::Mat img = t.mWidth > 0 ? cv::imdecode(bytes, kImreadFlags) : cv::Mat();
      if (!img.empty()) tex = toTexture(img, name);
    } else {
      // Uncompressed ARGB8888 texels (aiTexel is b, g, r, a), rows top to bottom.
      auto out = std::make_shared<Texture>();
      out->name = name;
      out->width = int(t.mWidth);
      out->height = int(t.mHeight);
      out->rgb.resize(size_t(t.mWidth) * t.mHeight * 3);
      for (size_t i = 0; i < size_t(t.mWidth) * t.mHeight; ++i) {
        out->rgb[3 * i] = t.pcData[i].r;
        out->rgb[3 * i + 1] = t.pcData[i].g;
        out->rgb[3 * i + 2] = t.pcData[i].b;
      }
      tex = out;
    }
    return add(key, tex, ref, "could not be decoded");
  }

  int file(const std::string& ref) {
    std::string rel = ref;
    std::replace(rel.begin(), rel.end(), '\\', '/');
    fs::path p(rel);
    std::error_code ec;
    fs::path resolved = p.is_absolute() ? p : dir_ / p;
    if (!fs::is_regular_file(resolved, ec) && fs::is_regular_file(dir_ / p.filename(), ec)) {
      resolved = dir_ / p.filename();  // e.g. an absolute path from another machine
    }
    fs::path canon = fs::weakly_canonical(resolved, ec);
    const std::string key = "file:" + (ec ? resolved.lexically_normal().string() : canon.string());
    if (auto it = byKey_.find(key); it != byKey_.end()) return it->second;
    if (!fs::is_regular_file(resolved, ec)) {
      byKey_[key] = -1;
      warn(ref, "not found (looked for " + resolved.string() + ")");
      return -1;
    }
    const cv::Mat img = cv::imread(resolved.string(), kImreadFlags);
    return add(key, img.empty() ? nullptr : toTexture(img, ref), ref, "could not be decoded");
  }

  int add(const std::string& key, std::shared_ptr<const Texture> tex, const std::string& ref, const char* why) {
    if (!tex || tex->width <= 0 || tex->height <= 0) {
      byKey_[key] = -1;
      warn(ref, why);
      return -1;
    }
    scene_.textures.push_back(std::move(tex));
    const int index = int(scene_.textures.size()) - 1;
    byKey_[key] = index;
    return index;
  }

  void warn(const std::string& ref, const std::string& what) {
    if (!warned_.insert(ref).second) return;
    std::fprintf(stderr, "justask: warning: %s: texture '%s' %s; using the material's flat diffuse colour\n",
                 meshPath_.c_str(), ref.c_str(), what.c_str());
    std::fflush(stderr);
  }

  Scene& scene_;
  const aiScene& ai_;
  std::string meshPath_;
  fs::path dir_;
  std::map<std::string, int> byKey_;
  std::set<std::string> warned_;
};

Vec3f clamp01(const aiColor4D& c) {
  auto f = [](float v) { return std::isfinite(v) ? std::min(1.0f, std::max(0.0f, v)) : 0.0f; };
  return {f(c.r), f(c.g), f(c.b)};
}

void readMaterials(const aiScene& ai, Scene& scene, TextureCache& textures) {
  for (unsigned i = 0; i < ai.mNumMaterials; ++i) {
    const aiMaterial* m = ai.mMaterials[i];
    Material mat;
    mat.name = m->GetName().C_Str();
    aiColor4D c;
    if (aiGetMaterialColor(m, AI_MATKEY_COLOR_DIFFUSE, &c) == AI_SUCCESS ||
        aiGetMaterialColor(m, AI_MATKEY_BASE_COLOR, &c) == AI_SUCCESS) {
      mat.diffuse = clamp01(c);
    }
    aiString tex;
    if (m->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS ||
        m->GetTexture(aiTextureType_BASE_COLOR, 0, &tex) == AI_SUCCESS) {
      mat.texture = textures.get(tex.C_Str());
    }
    // glTF gives textured materials a white base colour; the flat colour (used without
    // textures) is then the texture's mean.
    const bool white = mat.diffuse.x() >= 0.999f && mat.diffuse.y() >= 0.999f && mat.diffuse.z() >= 0.999f;
    if (mat.texture >= 0 && white) mat.diffuse = meanColor(*scene.textures[size_t(mat.texture)]);
    scene.materials.push_back(std::move(mat));
  }
}

/// Semantic ids carried by a mesh or node name: semanticMeshName(), or that with assimp's
/// glTF primitive suffix "-<k>".
bool idsFromName(const std::string& name, SemanticIds& ids) {
  if (parseSemanticMeshName(name, ids)) return true;
  const size_t dash = name.rfind('-');
  if (dash == std::string::npos || dash + 1 >= name.size()) return false;
  for (size_t k = dash + 1; k < name.size(); ++k) {
    if (!std::isdigit(static_cast<unsigned char>(name[k]))) return false;
  }
  return parseSemanticMeshName(name.substr(0, dash), ids);
}

/// Flattens the node tree into `scene` (positions, normals, uvs, colours, triangles).
class Flattener {
 public:
  Flattener(const aiScene& ai, Scene& scene, const std::string& path, bool yUp)
      : ai_(ai), s_(scene), path_(path), yUp_(yUp) {
    for (unsigned i = 0; i < ai.mNumMeshes; ++i) {
      anyUv_ = anyUv_ || ai.mMeshes[i]->HasTextureCoords(0);
      anyColor_ = anyColor_ || ai.mMeshes[i]->HasVertexColors(0);
    }
  }

  void run() { visit(ai_.mRootNode, aiMatrix4x4()); }

  /// Mesh index of each triangle added (for the PLY face labels).
  const std::vector<unsigned>& triangleMesh() const { return triangleMesh_; }

 private:
  Vec3f frame(const Vec3f& v) const { return yUp_ ? Vec3f{v.x(), -v.z(), v.y()} : v; }

  void visit(const aiNode* node, const aiMatrix4x4& parent) {
    if (!node) return;
    const aiMatrix4x4 global = parent * node->mTransformation;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      if (node->mMeshes[k] >= ai_.mNumMeshes) {
        throw FormatError(path_, "node '" + std::string(node->mName.C_Str()) + "'", "mesh index out of range");
      }
      addMesh(node->mMeshes[k], node, global);
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], global);
  }

  SemanticIds semanticsOf(const aiMesh& mesh, const aiNode* node) const {
    SemanticIds ids;
    if (idsFromName(mesh.mName.C_Str(), ids)) return ids;
    for (const aiNode* n = node; n; n = n->mParent) {
      if (idsFromName(n->mName.C_Str(), ids)) return ids;
    }
    return SemanticIds{};
  }

  void addMesh(unsigned meshIndex, const aiNode* node, const aiMatrix4x4& global) {
    const aiMesh& mesh = *ai_.mMeshes[meshIndex];
    if (mesh.mNumVertices == 0 || !mesh.mVertices) return;
    const std::string where = "mesh '" + std::string(mesh.mName.C_Str()) + "'";
    if (mesh.mMaterialIndex >= s_.materials.size()) throw FormatError(path_, where, "material index out of range");
    const size_t base = s_.positions.size();
    const size_t firstTriangle = s_.triangleCount();
    const SemanticIds ids = semanticsOf(mesh, node);

    const aiMatrix3x3 linear(global);
    aiMatrix3x3 normalMatrix = linear;
    normalMatrix.Inverse().Transpose();
    const bool mirrored = linear.Determinant() < 0;

    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = global * mesh.mVertices[v];
      s_.positions.push_back(frame({p.x, p.y, p.z}));
      if (mesh.HasNormals()) {
        aiVector3D n = normalMatrix * mesh.mNormals[v];
        const float len = n.Length();
        if (len > 0 && std::isfinite(len)) n /= len;
        s_.normals.push_back(frame({n.x, n.y, n.z}));
      } else {
        s_.normals.push_back({0, 0, 0});  // computed below
      }
      if (anyUv_) {
        s_.uvs.push_back(mesh.HasTextureCoords(0) ? Vec2f{mesh.mTextureCoords[0][v].x, mesh.mTextureCoords[0][v].y}
                                                  : Vec2f{0, 0});
      }
      if (anyColor_) {
        s_.colors.push_back(mesh.HasVertexColors(0) ? clamp01(mesh.mColors[0][v]) : Vec3f{1, 1, 1});
      }
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices < 3) continue;  // points and lines
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh.mNumVertices) {
          throw FormatError(path_, where + " face " + std::to_string(f),
                            "vertex index " + std::to_string(face.mIndices[k]) + " out of range");
        }
      }
      // aiProcess_Triangulate has split polygons already; a fan covers any it left.
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {
        uint32_t idx[3] = {uint32_t(base + face.mIndices[0]), uint32_t(base + face.mIndices[k]),
                           uint32_t(base + face.mIndices[k + 1])};
        if (mirrored) std::swap(idx[1], idx[2]);
        s_.indices.insert(s_.indices.end(), idx, idx + 3);
        s_.triangleMaterial.push_back(int(mesh.mMaterialIndex));
        s_.triangleSemantics.push_back(ids);
        triangleMesh_.push_back(meshIndex);
      }
    }
    if (!mesh.HasNormals()) computeNormals(base, firstTriangle);
  }

  /// Area-weighted vertex normals for the vertices from `base` on, from the triangles from
  /// `firstTriangle` on (one mesh without normals).
  void computeNormals(size_t base, size_t firstTriangle) {
    for (size_t t = firstTriangle; t < s_.triangleCount(); ++t) {
      const uint32_t* i = &s_.indices[3 * t];
      const Vec3f& a = s_.positions[i[0]];
      const Vec3f& b = s_.positions[i[1]];
      const Vec3f& c = s_.positions[i[2]];
      const Vec3f n = (b - a).cross(c - a);
      for (int k = 0; k < 3; ++k) s_.normals[i[k]] += n;
    }
    for (size_t v = base; v < s_.normals.size(); ++v) {
      Vec3f& n = s_.normals[v];
      const float len = length3(n);
      n = len > 0 && std::isfinite(len) ? Vec3f(n / len) : Vec3f{0, 0, 1};
    }
  }

  const aiScene& ai_;
  Scene& s_;
  std::string path_;
  bool yUp_;
  bool anyUv_ = false, anyColor_ = false;
  std::vector<unsigned> triangleMesh_;
};

/// Sets the per-triangle semantic ids from a PLY file's face labels.
void applyPlyLabels(const std::string& path, const detail::PlyFaceLabels& labels, const HouseFile* house,
                    const std::vector<unsigned>& triangleMesh, Scene& scene) {
  const size_t expected = labels.triangleCount();
  const size_t got = scene.triangleCount();
  bool oneMesh = true;
  for (unsigned m : triangleMesh) oneMesh = oneMesh && m == triangleMesh.front();
  if (expected != got || !oneMesh) {
    throw FormatError(path, "face labels",
                      "the file's " + std::to_string(labels.faceCount) + " faces give " + std::to_string(expected) +
                          " triangles but assimp read " + std::to_string(got) +
                          (oneMesh ? "" : " in several meshes") + "; cannot assign the per-face labels");
  }
  std::unordered_map<int, int> mpcat40Of;  // raw category_id -> mpcat40 index
  size_t t = 0;
  for (size_t f = 0; f < labels.faceCount; ++f) {
    SemanticIds ids;
    ids.instance = labels.segmentId.empty() ? -1 : labels.segmentId[f];
    if (!labels.categoryId.empty()) {
      const int raw = labels.categoryId[f];
      if (house) {
        auto it = mpcat40Of.find(raw);
        if (it == mpcat40Of.end()) it = mpcat40Of.emplace(raw, house->mpcat40OfMappingIndex(raw)).first;
        ids.category = it->second;
      } else {
        ids.category = raw;
      }
    }
    if (house && ids.instance >= 0 && size_t(ids.instance) < house->objects.size()) {
      ids.room = house->objects[size_t(ids.instance)].room;
    }
    const uint32_t n = labels.faceVertexCounts[f];
    for (uint32_t k = 2; k < n; ++k) scene.triangleSemantics[t++] = ids;
  }
}

/// Deepest node chain a glTF may have (assimp's importer recurses once per level).
constexpr size_t kMaxGltfNodeDepth = 256;

/// Checks a glTF's node tree before assimp walks it: child indices in range, no node reached
/// twice (a cycle or a shared child), depth at most kMaxGltfNodeDepth. Reads the JSON chunk
/// of a .glb (the binary buffers are not touched).
void checkGltfNodeTree(const std::string& path, bool binary) {
  std::string text;
  if (binary) {  // 12-byte header, then chunk 0: length, type "JSON", the JSON text
    requireRegularFile(path);
    std::ifstream in(path, std::ios::binary);
    char head[20] = {};
    in.read(head, 20);
    auto u32 = [&](size_t at) {
      uint32_t v = 0;
      for (int b = 3; b >= 0; --b) v = (v << 8) | uint8_t(head[at + size_t(b)]);
      return v;
    };
    if (in.gcount() < 20 || std::string(head, 4) != "glTF") throw FormatError(path, "header", "not a GLB file (no 'glTF' magic)");
    const uintmax_t size = fs::file_size(path);
    const uint32_t jsonLength = u32(12);
    if (u32(16) != 0x4E4F534Au || jsonLength > size - 20) {
      throw FormatError(path, "chunk 0", "expected a JSON chunk of at most " + std::to_string(size - 20) +
                                             " bytes, got " + std::to_string(jsonLength));
    }
    text.resize(jsonLength);
    in.read(text.data(), std::streamsize(jsonLength));
    if (size_t(in.gcount()) != jsonLength) throw FormatError(path, "chunk 0", "unexpected end of file");
  } else {
    text = readFile(path);
  }
  const nlohmann::json j = parseJson(text, path);
  if (!j.is_object() || !j.contains("nodes")) return;  // assimp reports what else is wrong
  const nlohmann::json& nodes = j["nodes"];
  if (!nodes.is_array()) throw FormatError(path, "nodes", "expected an array");
  const size_t n = nodes.size();
  std::vector<size_t> depth(n, 0);  // 0 = not reached yet
  std::vector<size_t> stack;
  std::vector<bool> isChild(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (!nodes[i].is_object() || !nodes[i].contains("children")) continue;
    const nlohmann::json& c = nodes[i]["children"];
    if (!c.is_array()) throw FormatError(path, "nodes[" + std::to_string(i) + "].children", "expected an array");
    for (const auto& k : c) {
      if (!isIntegerIn(k, 0, int64_t(n) - 1)) {
        throw FormatError(path, "nodes[" + std::to_string(i) + "].children",
                          "child " + k.dump() + " is not a node index (0 to " + std::to_string(n - 1) + ")");
      }
      isChild[k.get<size_t>()] = true;
    }
  }
  for (size_t root = 0; root < n; ++root) {
    if (isChild[root]) continue;
    depth[root] = 1;
    stack.assign(1, root);
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      if (!nodes[i].is_object() || !nodes[i].contains("children")) continue;
      for (const auto& k : nodes[i]["children"]) {
        const size_t c = k.get<size_t>();
        if (depth[c] != 0) throw FormatError(path, "nodes[" + std::to_string(c) + "]", "node reached twice in the node tree");
        depth[c] = depth[i] + 1;
        if (depth[c] > kMaxGltfNodeDepth) {
          throw FormatError(path, "nodes[" + std::to_string(c) + "]",
                            "node tree deeper than " + std::to_string(kMaxGltfNodeDepth) + " levels");
        }
        stack.push_back(c);
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (depth[i] == 0) throw FormatError(path, "nodes[" + std::to_string(i) + "]", "node in a cycle of the node tree");
  }
}

}  // namespace

const std::vector<std::string>& supportedMeshExtensions() {
  static const std::vector<std::string> kExtensions{".obj", ".ply", ".glb", ".gltf"};
  return kExtensions;
}

std::shared_ptr<const Scene> loadScene(const std::string& path, const LoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path + ": mesh file not found");
  if (!fs::is_regular_file(path, ec)) throw IoError(path + ": not a regular file");
  const fs::path fsPath(path);
  const std::string ext = lowerExtension(path);
  const auto& supported = supportedMeshExtensions();
  if (std::find(supported.begin(), supported.end(), ext) == supported.end()) {
    throw FormatError(path, "", "unsupported mesh format '" + fsPath.extension().string() +
                                    "' (supported: " + supportedList() + ")");
  }

  auto scene = std::make_shared<Scene>();
  scene->name = fsPath.stem().string();
  scene->source = path;

  // Our own readers go first over what assimp trusts: a PLY's counts and indices, a glTF's
  // node tree (assimp recurses into it).
  detail::PlyFaceLabels plyLabels;
  if (ext == ".ply") plyLabels = detail::readPlyFaceLabels(path);
  if (ext == ".glb" || ext == ".gltf") checkGltfNodeTree(path, ext == ".glb");

  {
    Assimp::Importer importer;
    // No post-processing that merges, reorders or pre-transforms meshes: the node transforms
    // are applied here, mesh names carry the semantic ids, and PLY face order must survive.
    const aiScene* ai = importer.ReadFile(path, 0);
    if (!ai) throw FormatError(path, "", std::string("assimp could not read it: ") + importer.GetErrorString());
    // assimp's triangulation asserts on empty faces; refuse them first.
    for (unsigned i = 0; i < ai->mNumMeshes; ++i) {
      const aiMesh* m = ai->mMeshes[i];
      for (unsigned f = 0; f < m->mNumFaces; ++f) {
        if (m->mFaces[f].mNumIndices == 0 || !m->mFaces[f].mIndices) {
          throw FormatError(path, "mesh '" + std::string(m->mName.C_Str()) + "' face " + std::to_string(f),
                            "face without vertices");
        }
      }
    }
    if (ai->mNumMeshes > 0) {
      ai = importer.ApplyPostProcessing(aiProcess_Triangulate);
      if (!ai) throw FormatError(path, "", std::string("assimp could not triangulate it: ") + importer.GetErrorString());
    }
    if (!ai->mRootNode || ai->mNumMeshes == 0) throw FormatError(path, "", "mesh has no faces");

    TextureCache textures(*scene, *ai, path);
    readMaterials(*ai, *scene, textures);
    Flattener flat(*ai, *scene, path, options.yUp);
    flat.run();
    if (scene->indices.empty()) throw FormatError(path, "", "mesh has no faces");

    // House file: rooms and objects, and the category mapping of the PLY face labels.
    std::string housePath = options.houseFile;
    if (housePath.empty()) {
      const fs::path guess = fsPath.parent_path() / (scene->name + ".house");
      if (fs::is_regular_file(guess, ec)) housePath = guess.string();
    }
    std::unique_ptr<HouseFile> house;
    if (!housePath.empty()) house = std::make_unique<HouseFile>(parseHouseFile(housePath));

    if (plyLabels.hasLabels()) applyPlyLabels(path, plyLabels, house.get(), flat.triangleMesh(), *scene);
    if (house) {
      scene->levels = std::move(house->levels);
      scene->rooms = std::move(house->rooms);
      scene->objects = std::move(house->objects);
    }
  }

  std::string semanticPath = options.semanticJson;
  if (semanticPath.empty()) {
    const fs::path guess = fsPath.parent_path() / (scene->name + "_semantic.json");
    if (fs::is_regular_file(guess, ec)) semanticPath = guess.string();
  }
  if (!semanticPath.empty()) readSemanticJson(semanticPath, *scene);

  scene->finalize();
  return scene;
}

}  // namespace justask::scene
