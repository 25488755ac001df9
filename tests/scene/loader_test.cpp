// Scene loaders: OBJ / PLY / GLB through assimp (meshes the tests write themselves with
// assimp's exporters), Matterport PLY face labels, .house files, the URDF robot.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

#include "../../scene/src/ply_labels.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/scene/house_file.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/mpcat40.h"
#include "justask/scene/robot.h"
#include "justask/scene/semantic_json.h"
#include "test_util.h"

namespace js = justask::scene;
using justask::FormatError;
using justask::IoError;
using justask::testing::freshDir;
using justask::testing::messageOf;

namespace {

// --- building small aiScenes and writing them with assimp's exporters ---

struct MeshSpec {
  std::string name;
  std::vector<aiVector3D> positions;
  std::vector<aiVector3D> uvs;    // empty or one per vertex
  std::vector<aiColor4D> colors;  // empty or one per vertex
  std::vector<std::vector<unsigned>> faces;
  unsigned material = 0;
  aiMatrix4x4 transform;  // of the mesh's own node (when nodePerMesh)
};

struct MaterialSpec {
  std::string name;
  aiColor4D diffuse{0.8f, 0.8f, 0.8f, 1};
  std::string texture;  // "" none, "*0" embedded, else a file name
};

aiMesh* makeMesh(const MeshSpec& s) {
  auto* m = new aiMesh;
  m->mName = s.name;
  m->mMaterialIndex = s.material;
  m->mNumVertices = unsigned(s.positions.size());
  m->mVertices = new aiVector3D[s.positions.size()];
  std::copy(s.positions.begin(), s.positions.end(), m->mVertices);
  if (!s.uvs.empty()) {
    m->mTextureCoords[0] = new aiVector3D[s.uvs.size()];
    std::copy(s.uvs.begin(), s.uvs.end(), m->mTextureCoords[0]);
    m->mNumUVComponents[0] = 2;
  }
  if (!s.colors.empty()) {
    m->mColors[0] = new aiColor4D[s.colors.size()];
    std::copy(s.colors.begin(), s.colors.end(), m->mColors[0]);
  }
  m->mNumFaces = unsigned(s.faces.size());
  m->mFaces = new aiFace[s.faces.size()];
  unsigned types = 0;
  for (size_t f = 0; f < s.faces.size(); ++f) {
    m->mFaces[f].mNumIndices = unsigned(s.faces[f].size());
    m->mFaces[f].mIndices = new unsigned[s.faces[f].size()];
    std::copy(s.faces[f].begin(), s.faces[f].end(), m->mFaces[f].mIndices);
    types |= s.faces[f].size() == 3 ? aiPrimitiveType_TRIANGLE : aiPrimitiveType_POLYGON;
  }
  m->mPrimitiveTypes = types;
  return m;
}

std::unique_ptr<aiScene> makeScene(const std::vector<MeshSpec>& meshes, const std::vector<MaterialSpec>& materials,
                                   bool nodePerMesh, const std::vector<uint8_t>* embeddedPng = nullptr) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("root");
  scene->mNumMeshes = unsigned(meshes.size());
  scene->mMeshes = new aiMesh*[meshes.size()];
  for (size_t i = 0; i < meshes.size(); ++i) scene->mMeshes[i] = makeMesh(meshes[i]);
  scene->mNumMaterials = unsigned(materials.size());
  scene->mMaterials = new aiMaterial*[materials.size()];
  for (size_t i = 0; i < materials.size(); ++i) {
    auto* mat = new aiMaterial;
    aiString name(materials[i].name);
    mat->AddProperty(&name, AI_MATKEY_NAME);
    mat->AddProperty(&materials[i].diffuse, 1, AI_MATKEY_COLOR_DIFFUSE);
    if (!materials[i].texture.empty()) {
      aiString tex(materials[i].texture);
      mat->AddProperty(&tex, AI_MATKEY_TEXTURE_DIFFUSE(0));
    }
    scene->mMaterials[i] = mat;
  }
  if (embeddedPng) {
    scene->mNumTextures = 1;
    scene->mTextures = new aiTexture*[1];
    auto* t = new aiTexture;
    t->mWidth = unsigned(embeddedPng->size());
    t->mHeight = 0;
    std::strcpy(t->achFormatHint, "png");
    auto* bytes = new uint8_t[embeddedPng->size()];
    std::memcpy(bytes, embeddedPng->data(), embeddedPng->size());
    t->pcData = reinterpret_cast<aiTexel*>(bytes);
    scene->mTextures[0] = t;
  }
  aiNode* root = scene->mRootNode;
  if (nodePerMesh) {
    root->mNumChildren = unsigned(meshes.size());
    root->mChildren = new aiNode*[meshes.size()];
    for (size_t i = 0; i < meshes.size(); ++i) {
      auto* n = new aiNode(meshes[i].name);
      n->mParent = root;
      n->mTransformation = meshes[i].transform;
      n->mNumMeshes = 1;
      n->mMeshes = new unsigned[1]{unsigned(i)};
      root->mChildren[i] = n;
    }
  } else {
    root->mNumMeshes = unsigned(meshes.size());
    root->mMeshes = new unsigned[meshes.size()];
    for (size_t i = 0; i < meshes.size(); ++i) root->mMeshes[i] = unsigned(i);
  }
  return scene;
}

void exportScene(const aiScene& scene, const char* format, const std::string& path) {
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, format, path) != AI_SUCCESS) {
    throw std::runtime_error(std::string("assimp export to ") + format + " failed: " + exporter.GetErrorString());
  }
}

// --- a minimal PNG writer (8-bit RGB, stored deflate blocks): the test target does not see
// OpenCV's headers, and the loader's OpenCV decoding is what is under test ---

uint32_t crc32(const std::string& bytes) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void putBigEndian(std::string& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out += char((v >> s) & 0xffu);
}

void pngChunk(std::string& png, const char* type, const std::string& data) {
  putBigEndian(png, uint32_t(data.size()));
  const std::string body = std::string(type, 4) + data;
  png += body;
  putBigEndian(png, crc32(body));
}

/// PNG bytes of a width x height RGB image (rows top to bottom, at most 64 KiB of pixels).
std::vector<uint8_t> encodePng(int width, int height, const std::vector<uint8_t>& rgb) {
  std::string raw;  // filter byte 0 before each row
  for (int y = 0; y < height; ++y) {
    raw += '\0';
    raw.append(reinterpret_cast<const char*>(rgb.data()) + size_t(y) * size_t(width) * 3, size_t(width) * 3);
  }
  std::string z = "\x78\x01";  // zlib header, then one final stored block
  const uint16_t len = uint16_t(raw.size());
  z += char(1);
  z += char(len & 0xff);
  z += char(len >> 8);
  z += char(~len & 0xff);
  z += char((~len >> 8) & 0xff);
  z += raw;
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521u;
    b = (b + a) % 65521u;
  }
  putBigEndian(z, (b << 16) | a);
  std::string ihdr;
  putBigEndian(ihdr, uint32_t(width));
  putBigEndian(ihdr, uint32_t(height));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit, RGB, deflate, no filter, no interlace
  std::string png = "\x89PNG\r\n\x1a\n";
  pngChunk(png, "IHDR", ihdr);
  pngChunk(png, "IDAT", z);
  pngChunk(png, "IEND", "");
  return std::vector<uint8_t>(png.begin(), png.end());
}

/// A 2x2 RGB test image: red, green / blue, white (rows top to bottom), as PNG bytes.
std::vector<uint8_t> testPng() {
  return encodePng(2, 2, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255});
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void expectTestImage(const js::Texture& t) {
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 2);
  const std::vector<uint8_t> expected{255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  EXPECT_EQ(t.rgb, expected);
}

MeshSpec quad(const std::string& name, float x0, unsigned material) {
  MeshSpec m;
  m.name = name;
  m.positions = {{x0, 0, 0}, {x0 + 1, 0, 0}, {x0 + 1, 1, 0.5f}, {x0, 1, 0.5f}};
  m.uvs = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2, 3}};
  m.material = material;
  return m;
}

MeshSpec triangle(const std::string& name, float x0, unsigned material) {
  MeshSpec m;
  m.name = name;
  m.positions = {{x0, 0, 0}, {x0 + 1, 0, 0}, {x0, 1, 2}};
  m.uvs = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}};
  m.material = material;
  return m;
}

/// Index of the first vertex at `p` (within 1e-5), or -1.
int vertexAt(const js::Scene& s, float x, float y, float z) {
  for (size_t i = 0; i < s.positions.size(); ++i) {
    const auto& q = s.positions[i];
    if (std::fabs(q.x() - x) < 1e-5f && std::fabs(q.y() - y) < 1e-5f && std::fabs(q.z() - z) < 1e-5f) return int(i);
  }
  return -1;
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace

// ---------------------------------------------------------------- mesh formats

TEST(SceneLoadTest, ObjWithSharedTextureFile) {
  const std::string dir = freshDir("load_obj");
  writeBytes(dir + "/tex.png", testPng());
  auto ai = makeScene({quad("wall", 0, 0), triangle("chair", 3, 1)},
                      {{"matA", {0.1f, 0.2f, 0.3f, 1}, "tex.png"}, {"matB", {0.4f, 0.5f, 0.6f, 1}, "tex.png"}}, false);
  exportScene(*ai, "obj", dir + "/house.obj");

  const auto scene = js::loadScene(dir + "/house.obj");
  EXPECT_EQ(scene->name, "house");
  EXPECT_EQ(scene->source, dir + "/house.obj");
  EXPECT_EQ(scene->triangleCount(), 3u);  // the quad is triangulated
  EXPECT_NEAR(scene->bounds.min.x(), 0, 1e-6);
  EXPECT_NEAR(scene->bounds.max.x(), 4, 1e-6);
  EXPECT_NEAR(scene->bounds.max.y(), 1, 1e-6);
  EXPECT_NEAR(scene->bounds.max.z(), 2, 1e-6);
  ASSERT_EQ(scene->uvs.size(), scene->positions.size());
  ASSERT_EQ(scene->normals.size(), scene->positions.size());
  const int v = vertexAt(*scene, 1, 1, 0.5f);
  ASSERT_GE(v, 0);
  EXPECT_FLOAT_EQ(scene->uvs[size_t(v)].x(), 1);
  EXPECT_FLOAT_EQ(scene->uvs[size_t(v)].y(), 1);

  // The texture file is decoded once and shared by both materials.
  ASSERT_EQ(scene->textures.size(), 1u);
  expectTestImage(*scene->textures[0]);
  int withTexture = 0;
  for (const auto& m : scene->materials) {
    if (m.name == "matA" || m.name == "matB") {
      EXPECT_EQ(m.texture, 0) << m.name;
      ++withTexture;
    }
    if (m.name == "matB") {
      EXPECT_NEAR(m.diffuse.x(), 0.4f, 1e-5);
      EXPECT_NEAR(m.diffuse.z(), 0.6f, 1e-5);
    }
  }
  EXPECT_EQ(withTexture, 2);
  // Triangles keep their own material.
  for (size_t t = 0; t < scene->triangleCount(); ++t) {
    const auto& p = scene->positions[scene->indices[3 * t]];
    EXPECT_EQ(scene->materials[size_t(scene->triangleMaterial[t])].name, p.x() < 2 ? "matA" : "matB");
  }
}

TEST(SceneLoadTest, ObjSemanticIdsFromGroupNames) {
  const std::string dir = freshDir("load_obj_sem");
  auto ai = makeScene({quad("sem_c1_i4_r0_wall", 0, 0), triangle("sem_c11_i-1_r2", 3, 0)}, {{"m", {}, ""}}, false);
  exportScene(*ai, "obj", dir + "/s.obj");
  const auto scene = js::loadScene(dir + "/s.obj");
  ASSERT_EQ(scene->triangleCount(), 3u);
  for (size_t t = 0; t < 3; ++t) {
    const bool wall = scene->positions[scene->indices[3 * t]].x() < 2;
    EXPECT_EQ(scene->triangleSemantics[t], wall ? (js::SemanticIds{1, 4, 0}) : (js::SemanticIds{11, -1, 2}));
  }
}

TEST(SceneLoadTest, PlyVertexColours) {
  const std::string dir = freshDir("load_ply");
  MeshSpec m = quad("", 0, 0);
  m.colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {1, 1, 1, 1}};
  auto ai = makeScene({m}, {{"m", {}, ""}}, false);
  exportScene(*ai, "ply", dir + "/colours.ply");

  const auto scene = js::loadScene(dir + "/colours.ply");
  EXPECT_EQ(scene->triangleCount(), 2u);
  ASSERT_EQ(scene->colors.size(), scene->positions.size());
  ASSERT_EQ(scene->uvs.size(), scene->positions.size());
  const int green = vertexAt(*scene, 1, 0, 0);
  const int white = vertexAt(*scene, 0, 1, 0.5f);
  ASSERT_GE(green, 0);
  ASSERT_GE(white, 0);
  EXPECT_FLOAT_EQ(scene->colors[size_t(green)].x(), 0);
  EXPECT_FLOAT_EQ(scene->colors[size_t(green)].y(), 1);
  EXPECT_FLOAT_EQ(scene->colors[size_t(green)].z(), 0);
  EXPECT_FLOAT_EQ(scene->colors[size_t(white)].z(), 1);
  EXPECT_FLOAT_EQ(scene->uvs[size_t(green)].x(), 1);
  EXPECT_FLOAT_EQ(scene->uvs[size_t(green)].y(), 0);
  // No semantic labels in a plain PLY: defaults.
  for (const auto& ids : scene->triangleSemantics) EXPECT_EQ(ids, js::SemanticIds{});
}

TEST(SceneLoadTest, GlbEmbeddedTextureAndSemanticIdsRoundTrip) {
  const std::string dir = freshDir("load_glb");
  const std::vector<uint8_t> png = testPng();
  MeshSpec a = quad("sem_c3_i0_r1", 0, 0);
  MeshSpec b = triangle("sem_c5_i1_r1", 0, 1);
  b.transform = aiMatrix4x4(1, 0, 0, 10, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1);  // node translated by x + 10
  auto ai = makeScene({a, b}, {{"matA", {0.2f, 0.3f, 0.4f, 1}, "*0"}, {"matB", {0.5f, 0.5f, 0.5f, 1}, "*0"}}, true,
                      &png);
  exportScene(*ai, "glb2", dir + "/scan.glb");

  const auto scene = js::loadScene(dir + "/scan.glb");
  ASSERT_EQ(scene->triangleCount(), 3u);
  EXPECT_NEAR(scene->bounds.max.x(), 11, 1e-5);
  EXPECT_GE(vertexAt(*scene, 10, 1, 2), 0);  // node transform applied
  size_t chairs = 0, tables = 0;
  for (size_t t = 0; t < scene->triangleCount(); ++t) {
    const bool isTable = scene->positions[scene->indices[3 * t]].x() >= 10;
    const js::SemanticIds& ids = scene->triangleSemantics[t];
    EXPECT_EQ(ids, isTable ? (js::SemanticIds{5, 1, 1}) : (js::SemanticIds{3, 0, 1})) << "triangle " << t;
    (isTable ? tables : chairs)++;
  }
  EXPECT_EQ(chairs, 2u);
  EXPECT_EQ(tables, 1u);
  // The embedded texture is decoded once, shared, with the right pixels.
  ASSERT_EQ(scene->textures.size(), 1u);
  expectTestImage(*scene->textures[0]);
  int textured = 0;
  for (const auto& m : scene->materials) textured += m.texture == 0;
  EXPECT_EQ(textured, 2);
  // glTF UVs survive the round trip (assimp flips v on export and import).
  const int v = vertexAt(*scene, 1, 1, 0.5f);
  ASSERT_GE(v, 0);
  EXPECT_NEAR(scene->uvs[size_t(v)].x(), 1, 1e-6);
  EXPECT_NEAR(scene->uvs[size_t(v)].y(), 1, 1e-6);
}

TEST(SceneLoadTest, SemanticIdsFromNodeNames) {
  const std::string dir = freshDir("load_glb_nodes");
  MeshSpec a = triangle("sem_c7_i2_r0", 0, 0);
  auto ai = makeScene({a}, {{"m", {}, ""}}, true);
  ai->mMeshes[0]->mName = "";  // only the node carries the ids
  exportScene(*ai, "glb2", dir + "/n.glb");
  const auto scene = js::loadScene(dir + "/n.glb");
  ASSERT_EQ(scene->triangleCount(), 1u);
  EXPECT_EQ(scene->triangleSemantics[0], (js::SemanticIds{7, 2, 0}));
}

TEST(SceneLoadTest, YUpConversion) {
  const std::string dir = freshDir("load_yup");
  auto ai = makeScene({triangle("t", 0, 0)}, {{"m", {}, ""}}, true);
  exportScene(*ai, "glb2", dir + "/y.glb");
  js::LoadOptions yUp;
  yUp.yUp = true;
  const auto asIs = js::loadScene(dir + "/y.glb");
  const auto turned = js::loadScene(dir + "/y.glb", yUp);
  ASSERT_EQ(asIs->positions.size(), turned->positions.size());
  for (size_t i = 0; i < asIs->positions.size(); ++i) {
    const auto& p = asIs->positions[i];
    const auto& q = turned->positions[i];
    EXPECT_FLOAT_EQ(q.x(), p.x());
    EXPECT_FLOAT_EQ(q.y(), -p.z());
    EXPECT_FLOAT_EQ(q.z(), p.y());
    const auto& n = asIs->normals[i];
    const auto& m = turned->normals[i];
    EXPECT_NEAR(m.x(), n.x(), 1e-6);
    EXPECT_NEAR(m.y(), -n.z(), 1e-6);
    EXPECT_NEAR(m.z(), n.y(), 1e-6);
  }
  // The vertex (0, 1, 2) of a y-up file is 2 m "forward" (-z... here +z = backward) and 1 m up.
  EXPECT_GE(vertexAt(*turned, 0, -2, 1), 0);
  EXPECT_NEAR(turned->bounds.max.z(), 1, 1e-6);
}

TEST(SceneLoadTest, MirroredNodeKeepsOutwardWinding) {
  const std::string dir = freshDir("load_mirror");
  MeshSpec plain = triangle("a", 0, 0);
  MeshSpec mirrored = triangle("b", 0, 0);
  mirrored.transform = aiMatrix4x4(-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1);  // x -> -x
  plain.positions = mirrored.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};  // faces +z
  auto ai = makeScene({plain, mirrored}, {{"m", {}, ""}}, true);
  exportScene(*ai, "glb2", dir + "/m.glb");
  const auto scene = js::loadScene(dir + "/m.glb");
  ASSERT_EQ(scene->triangleCount(), 2u);
  for (size_t t = 0; t < 2; ++t) {
    const auto& a = scene->positions[scene->indices[3 * t]];
    const auto& b = scene->positions[scene->indices[3 * t + 1]];
    const auto& c = scene->positions[scene->indices[3 * t + 2]];
    const float nz = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    EXPECT_GT(nz, 0) << "triangle " << t << " faces down after the mirror";
  }
}

TEST(SceneLoadTest, MissingTextureWarnsOnceAndUsesFlatColour) {
  const std::string dir = freshDir("load_missing_tex");
  auto ai = makeScene({quad("a", 0, 0), triangle("b", 3, 1)},
                      {{"matA", {0.9f, 0.1f, 0.2f, 1}, "missing.png"}, {"matB", {0.3f, 0.3f, 0.3f, 1}, "missing.png"}},
                      false);
  exportScene(*ai, "obj", dir + "/m.obj");
  ::testing::internal::CaptureStderr();
  const auto scene = js::loadScene(dir + "/m.obj");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(scene->textures.empty());
  for (const auto& m : scene->materials) EXPECT_EQ(m.texture, -1);
  bool found = false;
  for (const auto& m : scene->materials) {
    if (m.name == "matA") {
      found = true;
      EXPECT_NEAR(m.diffuse.x(), 0.9f, 1e-5);
      EXPECT_NEAR(m.diffuse.y(), 0.1f, 1e-5);
    }
  }
  EXPECT_TRUE(found);
  EXPECT_NE(err.find("missing.png"), std::string::npos) << err;
  EXPECT_NE(err.find(dir + "/m.obj"), std::string::npos) << err;
  EXPECT_NE(err.find("warning"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

TEST(SceneLoadTest, SemanticSidecarIsReadWhenPresent) {
  const std::string dir = freshDir("load_sidecar");
  auto ai = makeScene({triangle("sem_c3_i0_r0", 0, 0)}, {{"m", {}, ""}}, true);
  exportScene(*ai, "glb2", dir + "/h.glb");
  js::Scene meta;
  meta.name = "h";
  meta.levels.push_back({0, 0.0f, 2.5f});
  js::Room room;
  room.index = 0;
  room.code = 'k';
  room.type = "kitchen";
  room.polygon = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};
  room.box.min = {0, 0, 0};
  room.box.max = {4, 3, 2.5f};
  meta.rooms.push_back(room);
  justask::writeFileAtomic(dir + "/h_semantic.json", js::semanticJson(meta));

  const auto scene = js::loadScene(dir + "/h.glb");
  ASSERT_EQ(scene->rooms.size(), 1u);
  EXPECT_EQ(scene->rooms[0].code, 'k');
  EXPECT_EQ(scene->rooms[0].polygon.size(), 4u);
  ASSERT_EQ(scene->levels.size(), 1u);

  // An explicit sidecar that does not exist is an error naming it.
  js::LoadOptions opts;
  opts.semanticJson = dir + "/nope.json";
  EXPECT_NE(messageOf<IoError>([&] { js::loadScene(dir + "/h.glb", opts); }).find("nope.json"), std::string::npos);
}

TEST(SceneLoadTest, BadInputMessagesNameTheFile) {
  const std::string dir = freshDir("load_bad");
  // Missing file.
  const std::string missing = dir + "/absent.obj";
  const std::string m1 = messageOf<IoError>([&] { js::loadScene(missing); });
  EXPECT_NE(m1.find(missing), std::string::npos) << m1;

  // Unsupported extension.
  writeText(dir + "/points.xyz", "0 0 0\n1 0 0\n");
  const std::string m2 = messageOf<FormatError>([&] { js::loadScene(dir + "/points.xyz"); });
  EXPECT_NE(m2.find(dir + "/points.xyz"), std::string::npos) << m2;
  EXPECT_NE(m2.find(".obj .ply .glb .gltf"), std::string::npos) << m2;

  // A mesh without faces.
  writeText(dir + "/empty.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  const std::string m3 = messageOf<FormatError>([&] { js::loadScene(dir + "/empty.ply"); });
  EXPECT_NE(m3.find(dir + "/empty.ply"), std::string::npos) << m3;
  EXPECT_NE(m3.find("no faces"), std::string::npos) << m3;

  // A NaN vertex.
  writeText(dir + "/nan.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n");
  const std::string m4 = messageOf<FormatError>([&] { js::loadScene(dir + "/nan.ply"); });
  EXPECT_NE(m4.find(dir + "/nan.ply"), std::string::npos) << m4;
  EXPECT_NE(m4.find("vertex 1"), std::string::npos) << m4;
  EXPECT_NE(m4.find("non-finite"), std::string::npos) << m4;

  // Not a mesh at all: assimp's message, naming the file.
  writeText(dir + "/garbage.glb", "this is not a glb file");
  const std::string m5 = messageOf<FormatError>([&] { js::loadScene(dir + "/garbage.glb"); });
  EXPECT_EQ(m5.rfind(dir + "/garbage.glb: ", 0), 0u) << m5;
}

// ---------------------------------------------------------------- Matterport PLY labels

namespace {

template <typename T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

struct LabelledFace {
  std::vector<int32_t> vertices;
  int32_t material, segment, category;
};

/// A binary little-endian PLY in the house_segmentations layout.
std::string matterportPly(const std::vector<LabelledFace>& faces) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\ncomment a Matterport-style mesh\nelement vertex 5\n"
      "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty float tx\nproperty float ty\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nelement face " +
      std::to_string(faces.size()) +
      "\nproperty list uchar int vertex_indices\nproperty int material_id\nproperty int segment_id\n"
      "property int category_id\nend_header\n";
  const float xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 1}};
  for (int v = 0; v < 5; ++v) {
    for (float c : xyz[v]) put(s, c);
    for (float c : {0.0f, 0.0f, 1.0f, 0.25f * float(v), 0.5f}) put(s, c);
    for (uint8_t c : {uint8_t(200), uint8_t(100), uint8_t(50 + v)}) put(s, c);
  }
  for (const auto& f : faces) {
    put(s, uint8_t(f.vertices.size()));
    for (int32_t i : f.vertices) put(s, i);
    put(s, f.material);
    put(s, f.segment);
    put(s, f.category);
  }
  return s;
}

const char* kHouse =
    "ASCII 1.1\n"
    "H scan1 a 0 0 0 0 0 3 4 2 0 1  0 0 0 0 0  0 0 0 10 10 3  0 0 0 0 0\n"
    "L 0 2 -  5 5 0  0 0 -0.1 10 10 2.9  0 0 0 0 0\n"
    "R 0 0 0 0 b  2 2 1  0 0 0 4 4 2.5  2.5 0 0 0 0\n"
    "R 1 0 0 0 k  7 2 1  4 0 0 10 4 2.6  2.6 0 0 0 0\n"
    "P 0 0 1 d  4 1 0 4 2 2  0 0 0 0\n"
    "S 0 0 0 f  2 2 0  0 0 1  0 0 0 4 4 0  0 0 0 0 0\n"
    "S 1 1 0 f  7 2 0  0 0 1  4 0 0 10 4 0  0 0 0 0 0\n"
    "V 0 0 f  0 0 0  0 0 1  0 0 0\n"
    "V 1 0 f  0 4 0  0 0 1  0 0 0\n"
    "V 2 0 f  4 4 0  0 0 1  0 0 0\n"
    "V 3 0 f  4 0 0  0 0 1  0 0 0\n"
    "C 0 3 chair 3 chair 0 0 0 0 0\n"
    "C 1 12 kitchen#cabinet 7 cabinet 0 0 0 0 0\n"
    "C 2 1 wall 1 wall 0 0 0 0 0\n"
    "C 3 2 door 4 door 0 0 0 0 0\n"
    "O 0 0 0  1 1 0.5  1 0 0  0 1 0  0.3 0.3 0.5  0 0 0 0 0 0 0 0\n"
    "O 1 1 1  8 1 1  0 1 0  -1 0 0  0.5 0.3 1  0 0 0 0 0 0 0 0\n"
    "O 2 -1 -1  5 5 1  1 0 0  0 1 0  0.1 0.1 0.1  0 0 0 0 0 0 0 0\n"
    "E 0 0 7 0.5  1 1 0.5  0 0 0 1 1 1  0 0 0 0 0\n";

std::vector<LabelledFace> labelledFaces() {
  return {
      {{0, 1, 2}, 7, 0, 3},       // chair, object 0 in region 0
      {{0, 2, 3, 1}, 8, 1, 12},   // a quad: kitchen cabinet, object 1 in region 1
      {{1, 4, 2}, 9, 5, 999},     // a category this house does not list; object 5 does not exist
      {{2, 4, 3}, 10, -1, -1},    // unlabelled
  };
}

}  // namespace

TEST(SceneLoadTest, HostileMeshesFailCleanlyBeforeAssimpSeesThem) {
  const std::string dir = freshDir("load_hostile");
  auto errorOf = [&](const std::string& name, const std::string& content) {
    justask::writeFileAtomic(dir + "/" + name, content);
    return messageOf<FormatError>([&] { js::loadScene(dir + "/" + name); });
  };
  const std::string vertices =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string xyz(36, '\0');  // three vertices at the origin
  auto face = [](unsigned char n, std::initializer_list<int32_t> idx) {
    std::string s(1, char(n));
    for (int32_t i : idx) s.append(reinterpret_cast<const char*>(&i), 4);
    return s;
  };
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  // A header that never ends (assimp loops forever on it).
  std::string m = errorOf("endless.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
  EXPECT_NE(m.find("endless.ply: header: no 'end_header' line"), std::string::npos) << m;
  // A face list count that does not match the indices (assimp's triangulation crashes).
  m = errorOf("count.ply", vertices + faces + xyz + face(255, {0, 1, 2}));
  EXPECT_NE(m.find("count.ply: face 0:"), std::string::npos) << m;
  m = errorOf("index.ply", vertices + faces + xyz + face(3, {0, 1, 70000}));
  EXPECT_NE(m.find("index.ply: face 0: vertex index 70000"), std::string::npos) << m;
  m = errorOf("line.ply", vertices + faces + xyz + face(2, {0, 1}));
  EXPECT_NE(m.find("line.ply: face 0: bad vertex count 2"), std::string::npos) << m;
  // Declared counts the file cannot hold: refused before anything is allocated.
  m = errorOf("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
                          "property float y\nproperty float z\n" + faces + xyz);
  EXPECT_NE(m.find("huge.ply: header: element 'vertex' declares 1000000000000 vertices"), std::string::npos) << m;
  // A glTF node chain deeper than assimp's recursion can take, a cycle, a bad child index.
  std::string nodes;
  for (int i = 0; i < 5000; ++i) nodes += std::string(i ? "," : "") + "{\"children\":[" + std::to_string(i + 1) + "]}";
  nodes += ",{}";
  const std::string asset = R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[)";
  m = errorOf("deep.gltf", asset + nodes + "]}");
  EXPECT_NE(m.find("deep.gltf: nodes[256]: node tree deeper than 256 levels"), std::string::npos) << m;
  m = errorOf("cycle.gltf", asset + R"({"children":[1]},{"children":[0]}]})");
  EXPECT_NE(m.find("cycle.gltf: nodes[0]: node in a cycle"), std::string::npos) << m;
  m = errorOf("child.gltf", asset + R"({"children":[7]}]})");
  EXPECT_NE(m.find("child.gltf: nodes[0].children: child 7 is not a node index"), std::string::npos) << m;
  // The same in a GLB's JSON chunk.
  std::string json = asset + nodes + "]}";
  while (json.size() % 4) json += ' ';
  std::string glb = "glTF";
  auto u32 = [&](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(uint32_t(20 + json.size()));
  u32(uint32_t(json.size()));
  u32(0x4E4F534Au);
  glb += json;
  m = errorOf("deep.glb", glb);
  EXPECT_NE(m.find("deep.glb: nodes[256]: node tree deeper than 256 levels"), std::string::npos) << m;
}

TEST(PlyLabelsTest, ReadsFaceLabelsOfBinaryMatterportLayout) {
  const std::string dir = freshDir("ply_labels_bin");
  justask::writeFileAtomic(dir + "/scan1.ply", matterportPly(labelledFaces()));
  const auto labels = js::detail::readPlyFaceLabels(dir + "/scan1.ply");
  EXPECT_EQ(labels.vertexCount, 5u);
  EXPECT_EQ(labels.faceCount, 4u);
  EXPECT_EQ(labels.faceVertexCounts, (std::vector<uint32_t>{3, 4, 3, 3}));
  EXPECT_EQ(labels.materialId, (std::vector<int>{7, 8, 9, 10}));
  EXPECT_EQ(labels.segmentId, (std::vector<int>{0, 1, 5, -1}));
  EXPECT_EQ(labels.categoryId, (std::vector<int>{3, 12, 999, -1}));
  EXPECT_EQ(labels.triangleCount(), 5u);
}

TEST(PlyLabelsTest, ReadsAsciiWithAnyVertexLayout) {
  const std::string dir = freshDir("ply_labels_ascii");
  writeText(dir + "/a.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty uchar red\n"
            "property list uchar float extra\nproperty double y\nproperty double z\n"
            "element face 2\nproperty short category_id\nproperty list uchar uint vertex_index\n"
            "property ushort segment_id\nend_header\n"
            "0 1 2 0.5 0.5 0 0\n1 2 0 0 0\n0 3 1 9 1 0\n"
            "5 3 0 1 2 17\n-1 3 2 1 0 18\n");
  const auto labels = js::detail::readPlyFaceLabels(dir + "/a.ply");
  EXPECT_EQ(labels.categoryId, (std::vector<int>{5, -1}));
  EXPECT_EQ(labels.segmentId, (std::vector<int>{17, 18}));
  EXPECT_TRUE(labels.materialId.empty());
}

// Header lines as the grammar has them, or an error naming the line: what assimp reads must
// be what was checked (a fuzzed header with stray bytes made assimp run off its buffer).
TEST(PlyLabelsTest, HeaderLinesMustBeExactlyTheGrammars) {
  const std::string dir = freshDir("ply_labels_strict");
  const std::string head = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n";
  const std::string tail = "property float y\nproperty float z\nelement face 1\n"
                           "property list uchar int vertex_indices\nend_header\n";
  const std::pair<std::string, std::string> cases[] = {
      {"property float x extra\n", "unexpected 'extra' after the property's name"},
      {"property float \xff\xfe\n", "not printable ASCII"},
      {"property float x\x01\n", "not printable ASCII"},
      {"property float x;y\n", "has characters other than"},
  };
  for (const auto& [line, want] : cases) {
    writeText(dir + "/h.ply", head + line + tail);
    const std::string m = messageOf<FormatError>([&] { js::detail::readPlyFaceLabels(dir + "/h.ply"); });
    EXPECT_NE(m.find(dir + "/h.ply: header line 4"), std::string::npos) << m;
    EXPECT_NE(m.find(want), std::string::npos) << m;
  }
  writeText(dir + "/e.ply", "ply\nformat ascii 1.0 x\n");
  EXPECT_NE(messageOf<FormatError>([&] { js::detail::readPlyFaceLabels(dir + "/e.ply"); }).find("after the format"),
            std::string::npos);
}

TEST(PlyLabelsTest, PlainPlyHasNoLabelsAndBadHeaderNamesTheLine) {
  const std::string dir = freshDir("ply_labels_plain");
  writeText(dir + "/p.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_FALSE(js::detail::readPlyFaceLabels(dir + "/p.ply").hasLabels());
  writeText(dir + "/bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty flot x\nend_header\n");
  const std::string m = messageOf<FormatError>([&] { js::detail::readPlyFaceLabels(dir + "/bad.ply"); });
  EXPECT_NE(m.find(dir + "/bad.ply: header line 4"), std::string::npos) << m;
  writeText(dir + "/short.ply",
            "ply\nformat binary_little_endian 1.0\nelement face 2\nproperty list uchar int vertex_indices\n"
            "property int category_id\nend_header\n\x03");
  const std::string m2 = messageOf<FormatError>([&] { js::detail::readPlyFaceLabels(dir + "/short.ply"); });
  EXPECT_NE(m2.find("face 0"), std::string::npos) << m2;
}

TEST(PlyLabelsTest, LoadSceneMapsCategoriesThroughTheHouseFile) {
  const std::string dir = freshDir("ply_labels_house");
  justask::writeFileAtomic(dir + "/scan1.ply", matterportPly(labelledFaces()));
  writeText(dir + "/scan1.house", kHouse);
  const auto scene = js::loadScene(dir + "/scan1.ply");
  ASSERT_EQ(scene->triangleCount(), 5u);
  const std::vector<js::SemanticIds> expected{
      {3, 0, 0},    // chair
      {7, 1, 1},    // kitchen cabinet -> mpcat40 cabinet, both triangles of the quad
      {7, 1, 1},
      {41, 5, -1},  // unknown raw category -> unlabeled; no object 5 -> no room
      {0, -1, -1},  // unlabelled -> void
  };
  EXPECT_EQ(scene->triangleSemantics, expected);
  EXPECT_EQ(scene->rooms.size(), 2u);
  EXPECT_EQ(scene->objects.size(), 3u);
  ASSERT_FALSE(scene->colors.empty());
  const int v4 = vertexAt(*scene, 2, 0, 1);
  ASSERT_GE(v4, 0);
  EXPECT_NEAR(scene->colors[size_t(v4)].z(), 54.0f / 255.0f, 1e-6);
  EXPECT_NEAR(scene->uvs[size_t(v4)].x(), 1.0f, 1e-6);
}

TEST(PlyLabelsTest, WithoutHouseFileCategoriesStayRaw) {
  const std::string dir = freshDir("ply_labels_raw");
  justask::writeFileAtomic(dir + "/scan1.ply", matterportPly(labelledFaces()));
  const auto scene = js::loadScene(dir + "/scan1.ply");
  const std::vector<js::SemanticIds> expected{{3, 0, -1}, {12, 1, -1}, {12, 1, -1}, {999, 5, -1}, {-1, -1, -1}};
  EXPECT_EQ(scene->triangleSemantics, expected);
  EXPECT_TRUE(scene->rooms.empty());

  // An explicit house file elsewhere works the same as one beside the mesh.
  writeText(dir + "/other.house", kHouse);
  js::LoadOptions opts;
  opts.houseFile = dir + "/other.house";
  EXPECT_EQ(js::loadScene(dir + "/scan1.ply", opts)->triangleSemantics[1], (js::SemanticIds{7, 1, 1}));
}

// ---------------------------------------------------------------- .house files

TEST(HouseFileTest, ParsesLevelsRegionsCategoriesObjects) {
  const std::string dir = freshDir("house_parse");
  writeText(dir + "/scan1.house", kHouse);
  const js::HouseFile house = js::parseHouseFile(dir + "/scan1.house");
  ASSERT_EQ(house.levels.size(), 1u);
  EXPECT_FLOAT_EQ(house.levels[0].floorZ, -0.1f);
  EXPECT_FLOAT_EQ(house.levels[0].ceilingZ, 2.9f);
  ASSERT_EQ(house.rooms.size(), 2u);
  EXPECT_EQ(house.rooms[1].index, 1);
  EXPECT_EQ(house.rooms[1].code, 'k');
  EXPECT_EQ(house.rooms[1].type, "kitchen");
  EXPECT_EQ(house.rooms[0].type, "bedroom");
  EXPECT_EQ(house.rooms[1].level, 0);
  EXPECT_FLOAT_EQ(house.rooms[1].box.min.x(), 4);
  EXPECT_FLOAT_EQ(house.rooms[1].box.max.z(), 2.6f);
  EXPECT_TRUE(house.rooms[1].polygon.empty());  // its surface has no vertices
  // Region 0's floor outline, given clockwise, comes back counter-clockwise.
  ASSERT_EQ(house.rooms[0].polygon.size(), 4u);
  const std::vector<std::pair<float, float>> ccw{{4, 0}, {4, 4}, {0, 4}, {0, 0}};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_FLOAT_EQ(house.rooms[0].polygon[i].x(), ccw[i].first) << i;
    EXPECT_FLOAT_EQ(house.rooms[0].polygon[i].y(), ccw[i].second) << i;
  }
  ASSERT_EQ(house.categories.size(), 4u);
  EXPECT_EQ(house.categories[1].mappingName, "kitchen cabinet");
  EXPECT_EQ(house.categories[1].mappingIndex, 12);
  EXPECT_EQ(house.categories[1].mpcat40, 7);
  EXPECT_EQ(house.categories[1].mpcat40Name, "cabinet");
  EXPECT_EQ(house.mpcat40OfMappingIndex(12), 7);
  EXPECT_EQ(house.mpcat40OfMappingIndex(-1), 0);
  EXPECT_EQ(house.mpcat40OfMappingIndex(500), 41);
  ASSERT_EQ(house.objects.size(), 3u);
  const js::SceneObject& o = house.objects[1];
  EXPECT_EQ(o.index, 1);
  EXPECT_EQ(o.room, 1);
  EXPECT_EQ(o.category, 7);
  EXPECT_EQ(o.categoryName, "cabinet");
  EXPECT_FLOAT_EQ(o.center.x(), 8);
  EXPECT_FLOAT_EQ(o.axis0.y(), 1);
  EXPECT_FLOAT_EQ(o.axis1.x(), -1);
  EXPECT_FLOAT_EQ(o.halfSize.x(), 0.5f);
  EXPECT_FLOAT_EQ(o.halfSize.z(), 1);
  EXPECT_EQ(house.objects[2].room, -1);
  EXPECT_EQ(house.objects[2].category, 0);
  EXPECT_EQ(house.objects[2].categoryName, "void");

  js::Scene scene;
  js::readHouseFile(dir + "/scan1.house", scene);
  EXPECT_EQ(scene.rooms.size(), 2u);
  EXPECT_EQ(scene.objects.size(), 3u);
  EXPECT_EQ(scene.levels.size(), 1u);
}

TEST(HouseFileTest, MalformedRecordsNameTheFileAndLine) {
  const std::string dir = freshDir("house_bad");
  const std::string path = dir + "/bad.house";
  auto messageFor = [&](const std::string& text) {
    writeText(path, text);
    return messageOf<FormatError>([&] { js::parseHouseFile(path); });
  };
  std::string m = messageFor("ASCII 1.1\nH x\nR 0 0 0 0 b 1 2\n");
  EXPECT_NE(m.find(path + ": line 3: R record needs 14 fields"), std::string::npos) << m;
  m = messageFor("ASCII 1.1\nC 0 3 chair 3 chair\nO 0 -1 0  1 1 x  1 0 0  0 1 0  1 1 1\n");
  EXPECT_NE(m.find(path + ": line 3:"), std::string::npos) << m;
  EXPECT_NE(m.find("'x'"), std::string::npos) << m;
  m = messageFor("ASCII 1.1\nO 0 -1 4  1 1 1  1 0 0  0 1 0  1 1 1\n");
  EXPECT_NE(m.find(path + ": line 2: O record: category_index 4 names no C record"), std::string::npos) << m;
  m = messageFor("ASCII 1.1\nC 0 3 chair 77 chair\n");
  EXPECT_NE(m.find(path + ": line 2:"), std::string::npos) << m;
  EXPECT_NE(m.find("mpcat40_index 77"), std::string::npos) << m;
  m = messageFor("ASCII 1.0\n");
  EXPECT_NE(m.find(path + ": line 1:"), std::string::npos) << m;
  m = messageFor("ASCII 1.1\n\nQ 1 2 3\n");
  EXPECT_NE(m.find(path + ": line 3: unknown record type 'Q'"), std::string::npos) << m;
  m = messageFor("ASCII 1.1\nS 0 -1 0 f\nV 0 3 f  0 0 0\n");
  EXPECT_NE(m.find(path + ": line 3: V record: surface_index 3 names no S record"), std::string::npos) << m;
  m = messageFor("ASCII 1.1\nR 1 0 0 0 b  2 2 1  0 0 0 4 4 2.5  2.5\n");
  EXPECT_NE(m.find(path + ": line 2: region index 1 is out of order"), std::string::npos) << m;
  EXPECT_NE(messageOf<IoError>([&] { js::parseHouseFile(dir + "/none.house"); }).find(dir + "/none.house"),
            std::string::npos);
}

// ---------------------------------------------------------------- URDF robot

namespace {
void expectSameRobot(const js::Robot& a, const js::Robot& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_DOUBLE_EQ(a.cameraHeight, b.cameraHeight);
  EXPECT_DOUBLE_EQ(a.baseRadius, b.baseRadius);
  EXPECT_DOUBLE_EQ(a.bodyHeight, b.bodyHeight);
  EXPECT_DOUBLE_EQ(a.maxStep, b.maxStep);
  EXPECT_EQ(a.imageWidth, b.imageWidth);
  EXPECT_EQ(a.imageHeight, b.imageHeight);
  EXPECT_DOUBLE_EQ(a.vfov, b.vfov);
}
const std::string kAsset = std::string(JUSTASK_SOURCE_DIR) + "/assets/robots/default.urdf";
}  // namespace

TEST(RobotTest, DefaultAssetMatchesEmbeddedCopy) {
  const js::Robot fromAsset = js::loadRobot(kAsset);
  const js::Robot embedded = js::defaultRobot();
  expectSameRobot(fromAsset, embedded);
  EXPECT_EQ(justask::readFile(kAsset), std::string(js::defaultRobotUrdf()));
  EXPECT_EQ(embedded.name, "justask_default");
  EXPECT_DOUBLE_EQ(embedded.cameraHeight, 1.5);
  EXPECT_DOUBLE_EQ(embedded.baseRadius, 0.2);
  EXPECT_DOUBLE_EQ(embedded.bodyHeight, 1.6);
  EXPECT_DOUBLE_EQ(embedded.maxStep, 0.3);
  EXPECT_EQ(embedded.imageWidth, 640);
  EXPECT_EQ(embedded.imageHeight, 480);
  EXPECT_DOUBLE_EQ(embedded.vfov, 1.0471975511965976);
}

TEST(RobotTest, CustomUrdfWithFootprintAndIntermediateLinks) {
  const std::string dir = freshDir("robot_custom");
  writeText(dir + "/tall.urdf", R"(<?xml version="1.0"?>
<robot name="tall">
  <!-- <justask camera_width="1" camera_height="1"/> in a comment does not count -->
  <link name="base_footprint"/>
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.5" rpy="0 0 0.7"/>
      <geometry><cylinder radius="0.3" length="1.0"/></geometry>
    </collision>
  </link>
  <link name="mast"/>
  <link name="camera_link"/>
  <joint name="j0" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/><origin xyz="0 0 0.1"/>
  </joint>
  <joint name="j1" type="fixed">
    <parent link="base_link"/><child link="mast"/><origin xyz="0.05 0 0.9" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="j2" type="fixed">
    <parent link="mast"/><child link="camera_link"/><origin xyz="-0.25 0 0"/>
  </joint>
  <justask camera_width='320' camera_height="240" vfov="0.8" max_step="0.15"/>
</robot>
)");
  const js::Robot r = js::loadRobot(dir + "/tall.urdf");
  EXPECT_EQ(r.name, "tall");
  EXPECT_NEAR(r.cameraHeight, 1.25, 1e-9);  // 0.1 + 0.9, then -0.25 along the pitched x axis = +z
  EXPECT_NEAR(r.bodyHeight, 1.1, 1e-9);     // 0.1 + 0.5 + 1.0 / 2
  EXPECT_DOUBLE_EQ(r.baseRadius, 0.3);
  EXPECT_EQ(r.imageWidth, 320);
  EXPECT_EQ(r.imageHeight, 240);
  EXPECT_DOUBLE_EQ(r.vfov, 0.8);
  EXPECT_DOUBLE_EQ(r.maxStep, 0.15);
}

TEST(RobotTest, ErrorsNameTheFileAndWhatIsMissing) {
  const std::string dir = freshDir("robot_bad");
  const std::string path = dir + "/r.urdf";
  auto messageFor = [&](const std::string& text) {
    writeText(path, text);
    return messageOf<FormatError>([&] { js::loadRobot(path); });
  };
  const std::string body =
      "<link name=\"base_link\"><collision><geometry><cylinder radius=\"0.2\" length=\"1.6\"/></geometry>"
      "</collision></link>";
  std::string m = messageFor("<robot name=\"r\">" + body + "</robot>");
  EXPECT_NE(m.find(path + ": link 'camera_link': missing"), std::string::npos) << m;
  m = messageFor(
      "<robot name=\"r\"><link name=\"base_link\"/><link name=\"camera_link\"/><joint name=\"j\" type=\"fixed\">"
      "<parent link=\"base_link\"/><child link=\"camera_link\"/><origin xyz=\"0 0 1.5\"/></joint></robot>");
  EXPECT_NE(m.find(path + ": link 'base_link': has no <collision> cylinder"), std::string::npos) << m;
  const std::string camera =
      "<link name=\"camera_link\"/><joint name=\"j\" type=\"fixed\"><parent link=\"base_link\"/>"
      "<child link=\"camera_link\"/><origin xyz=\"0 0 1.5\"/></joint>";
  m = messageFor("<robot name=\"r\">" + body + camera + "<justask vfow=\"1\"/></robot>");
  EXPECT_NE(m.find(path + ": <justask> attribute 'vfow': unknown attribute"), std::string::npos) << m;
  m = messageFor("<robot name=\"r\">" + body + camera + "<justask camera_width=\"-4\"/></robot>");
  EXPECT_NE(m.find("camera_width"), std::string::npos) << m;
  // Finite but absurd sizes (a 1e38 m radius tripped an Embree assertion).
  m = messageFor("<robot name=\"r\"><link name=\"base_link\"><collision><geometry><cylinder radius=\"1e38\" "
                 "length=\"1.6\"/></geometry></collision></link>" + camera + "</robot>");
  EXPECT_NE(m.find(path + ": link 'base_link' collision cylinder: radius"), std::string::npos) << m;
  EXPECT_NE(m.find("must be at most 100 m"), std::string::npos) << m;
  m = messageFor("<robot name=\"r\">" + body + camera + "<justask max_step=\"1e30\"/></robot>");
  EXPECT_NE(m.find("max_step"), std::string::npos) << m;
  // Without the <justask> element the intrinsics keep their defaults.
  writeText(path, "<robot name=\"r\">" + body + camera + "</robot>");
  const js::Robot r = js::loadRobot(path);
  EXPECT_EQ(r.imageWidth, 640);
  EXPECT_DOUBLE_EQ(r.cameraHeight, 1.5);
  EXPECT_DOUBLE_EQ(r.bodyHeight, 0.8);  // a cylinder centred on base_link: half of it below the floor

  EXPECT_NE(messageOf<IoError>([&] { js::loadRobot(dir + "/none.urdf"); }).find(dir + "/none.urdf"),
            std::string::npos);
  ::testing::internal::CaptureStderr();  // urdfdom prints its own parse error
  m = messageFor("<robot name=\"r\"><link name=");
  ::testing::internal::GetCapturedStderr();
  EXPECT_NE(m.find(path + ": not a valid URDF"), std::string::npos) << m;
}
