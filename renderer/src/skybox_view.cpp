#include "justask/renderer/skybox_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <thread>

#include <sched.h>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include <opencv2/imgcodecs.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/renderer/camera.h"
#include "justask/renderer/panorama.h"

namespace justask::renderer {

namespace {

namespace fs = std::filesystem;

std::string smallName(const std::string& pano) { return pano + "_skybox_small.jpg"; }
std::string faceName(const std::string& pano, int k) { return pano + "_skybox" + std::to_string(k) + "_sami.jpg"; }

cv::Mat readOrThrow(const std::string& path, int flags) {
  if (!fs::exists(path)) throw IoError("skybox image not found: " + path);
  cv::Mat m = cv::imread(path, flags);
  if (m.empty()) throw IoError("cannot read skybox image: " + path);
  return m;
}

// A BGR face image (OpenCV) into RGB texels of GL face skyboxGlFace(k).
void storeFace(SkyboxTextures& sky, int k, const cv::Mat& bgr) {
  const int n = sky.size;
  sky.rgb.resize(6 * size_t(n) * size_t(n) + 1);  // + 1: the sampler reads texels in pairs
  uint32_t* t = sky.rgb.data() + size_t(skyboxGlFace(k)) * size_t(n) * size_t(n);
  for (int r = 0; r < n; ++r) {
    const uint8_t* src = bgr.ptr<uint8_t>(r);
    uint32_t* dst = t + size_t(r) * size_t(n);
    for (int c = 0; c < n; ++c) {
      dst[c] = uint32_t(src[3 * c + 2]) | uint32_t(src[3 * c + 1]) << 8 | uint32_t(src[3 * c]) << 16;
    }
  }
}

}  // namespace

bool hasSkybox(const std::string& dir, const std::string& pano) {
  if (fs::exists(joinPath(dir, smallName(pano)))) return true;
  for (int k = 0; k < 6; ++k) {
    if (!fs::exists(joinPath(dir, faceName(pano, k)))) return false;
  }
  return true;
}

SkyboxTextures loadSkyboxTextures(const std::string& dir, const std::string& pano,
                                  const Eigen::Matrix3d& rotation, bool depth) {
  SkyboxTextures sky;
  sky.rotation = rotation;
  const std::string small = joinPath(dir, smallName(pano));
  if (fs::exists(small) || !fs::exists(joinPath(dir, faceName(pano, 0)))) {
    const cv::Mat img = readOrThrow(small, cv::IMREAD_COLOR);
    if (img.cols != 6 * img.rows) {
      throw InvalidArgument(small + ": a small skybox is six square faces side by side, got " +
                            std::to_string(img.cols) + "x" + std::to_string(img.rows));
    }
    sky.size = img.rows;
    for (int k = 0; k < 6; ++k) storeFace(sky, k, img(cv::Rect(k * sky.size, 0, sky.size, sky.size)));
  } else {
    for (int k = 0; k < 6; ++k) {
      const std::string path = joinPath(dir, faceName(pano, k));
      const cv::Mat img = readOrThrow(path, cv::IMREAD_COLOR);
      if (img.cols != img.rows || (k > 0 && img.rows != sky.size)) {
        throw InvalidArgument(path + ": skybox faces must be square and of one size, got " +
                              std::to_string(img.cols) + "x" + std::to_string(img.rows));
      }
      sky.size = img.rows;
      storeFace(sky, k, img);
    }
  }
  if (depth) {
    const std::string path = joinPath(dir, pano + "_skybox_depth_small.png");
    const cv::Mat img = readOrThrow(path, cv::IMREAD_UNCHANGED);
    if (img.type() != CV_16UC1 || img.cols != 6 * img.rows) {
      throw InvalidArgument(path + ": a depth skybox is six square 16-bit faces side by side");
    }
    sky.depthSize = img.rows;
    const int n = sky.depthSize;
    for (int k = 0; k < 6; ++k) {
      std::vector<uint16_t>& t = sky.depth[size_t(skyboxGlFace(k))];
      t.resize(size_t(n) * size_t(n));
      for (int r = 0; r < n; ++r) {
        const uint16_t* src = img.ptr<uint16_t>(r) + k * n;
        std::copy(src, src + n, &t[size_t(r) * size_t(n)]);
      }
    }
  }
  return sky;
}

namespace {

// Texel coordinates of a cube-map lookup (OpenGL's face selection, GL_CLAMP_TO_EDGE, linear).
struct Tap {
  int face;
  int i0, i1, j0, j1;  // clamped texel columns / rows
  float a, b;          // weights of i1 and j1
};

inline Tap lookup(float dx, float dy, float dz, int n) {
  const float ax = std::fabs(dx), ay = std::fabs(dy), az = std::fabs(dz);
  Tap t;
  float sc, tc, ma;
  if (ax >= ay && ax >= az) {
    ma = ax;
    if (dx > 0) t.face = 0, sc = -dz, tc = -dy;
    else t.face = 1, sc = dz, tc = -dy;
  } else if (ay >= az) {
    ma = ay;
    if (dy > 0) t.face = 2, sc = dx, tc = dz;
    else t.face = 3, sc = dx, tc = -dz;
  } else {
    ma = az;
    if (dz > 0) t.face = 4, sc = dx, tc = -dy;
    else t.face = 5, sc = -dx, tc = -dy;
  }
  // Texel coordinates u = (sc / ma + 1) n / 2 - 1/2, in [-1/2, n - 1/2].
  const float hn = 0.5f * float(n), k = hn / ma;
  const float u = sc * k + (hn - 0.5f), v = tc * k + (hn - 0.5f);
  // Floor by truncation after a shift (std::floor is a libm call without SSE4.1).
  const int iu = int(u + 1.0f) - 1, iv = int(v + 1.0f) - 1;  // in [-1, n - 1]
  t.a = u - float(iu);
  t.b = v - float(iv);
  t.i0 = std::max(iu, 0);
  t.i1 = std::min(iu + 1, n - 1);
  t.j0 = std::max(iv, 0);
  t.j1 = std::min(iv + 1, n - 1);
  return t;
}

}  // namespace

namespace {

// The cores this process may run on.
int availableCores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, int(std::thread::hardware_concurrency()));
}

// Bilinear blend of four packed 0x00RRGGBB texels in 8-bit fixed point (as texture units
// filter; R and B in one multiply), weights ia, ib in 0..256 along the columns and rows; writes
// B, G, R.
inline void blendBgr(uint32_t p00, uint32_t p01, uint32_t p10, uint32_t p11, uint32_t ia, uint32_t ib,
                     uint8_t* out) {
  const uint32_t w00 = ((256 - ia) * (256 - ib)) >> 8, w01 = (ia * (256 - ib)) >> 8, w10 = ((256 - ia) * ib) >> 8;
  const uint32_t w11 = 256 - w00 - w01 - w10;
  constexpr uint32_t kRB = 0x00FF00FFu;
  const uint32_t rb =
      (((p00 & kRB) * w00 + (p01 & kRB) * w01 + (p10 & kRB) * w10 + (p11 & kRB) * w11 + 0x00800080u) >> 8) & kRB;
  const uint32_t g = (((p00 >> 8) & 0xFFu) * w00 + ((p01 >> 8) & 0xFFu) * w01 + ((p10 >> 8) & 0xFFu) * w10 +
                      ((p11 >> 8) & 0xFFu) * w11 + 0x80u) >> 8;
  out[0] = uint8_t(rb >> 16);
  out[1] = uint8_t(g);
  out[2] = uint8_t(rb);
}

// RGB only, in two passes per row: the cube-map lookups branch-free (the compiler vectorises
// them), then the texel fetches and the blend. Same arithmetic as lookup() and sampleRows().
void sampleRowsRgb(const SkyboxTextures& sky, const float* d0, const float* ddx, const float* ddy, int width,
                   int y0, int y1, uint8_t* bgr, int xFrom = 0) {
  const int n = sky.size;
  const float hn = 0.5f * float(n), c = hn - 0.5f;
  const size_t w = size_t(width);
  std::vector<int32_t> face(w), i0(w), i1(w), j0(w), j1(w);
  std::vector<uint32_t> wa(w), wb(w);
  const uint32_t* faces[6];
  for (int f = 0; f < 6; ++f) faces[f] = sky.rgbFace(f);
  for (int y = y0; y < y1; ++y) {
    const float fy = float(y);
    const float rowX = d0[0] + fy * ddy[0], rowY = d0[1] + fy * ddy[1], rowZ = d0[2] + fy * ddy[2];
    for (int x = xFrom; x < width; ++x) {
      const float fx = float(x);
      const float dx = rowX + fx * ddx[0], dy = rowY + fx * ddx[1], dz = rowZ + fx * ddx[2];
      const float ax = std::fabs(dx), ay = std::fabs(dy), az = std::fabs(dz);
      // Non-short-circuit tests and plain selects keep the loop free of branches.
      const bool xm = (ax >= ay) & (ax >= az), ym = !xm & (ay >= az);
      const float ma = xm ? ax : (ym ? ay : az);
      const float sx = dx > 0 ? -dz : dz, sy = dx, sz = dz > 0 ? dx : -dx;
      const float ty = dy > 0 ? dz : -dz;
      const float sc = xm ? sx : (ym ? sy : sz);
      const float tc = ym ? ty : -dy;
      const int fx0 = int(dx <= 0), fy0 = 2 + int(dy <= 0), fz0 = 4 + int(dz <= 0);
      face[size_t(x)] = xm ? fx0 : (ym ? fy0 : fz0);
      const float k = hn / ma;
      const float u = sc * k + c, v = tc * k + c;
      const int iu = int(u + 1.0f) - 1, iv = int(v + 1.0f) - 1;
      // Through int32: a float to uint32 conversion is a branch without AVX-512.
      wa[size_t(x)] = uint32_t(int32_t((u - float(iu)) * 256.0f + 0.5f));
      wb[size_t(x)] = uint32_t(int32_t((v - float(iv)) * 256.0f + 0.5f));
      i0[size_t(x)] = std::max(iu, 0);
      i1[size_t(x)] = std::min(iu + 1, n - 1);
      j0[size_t(x)] = std::max(iv, 0) * n;
      j1[size_t(x)] = std::min(iv + 1, n - 1) * n;
    }
    uint8_t* out = bgr + size_t(y) * size_t(width) * 3;
    for (int x = xFrom; x < width; ++x) {
      const uint32_t* tex = faces[face[size_t(x)]];
      const uint32_t p00 = tex[j0[size_t(x)] + i0[size_t(x)]], p01 = tex[j0[size_t(x)] + i1[size_t(x)]];
      const uint32_t p10 = tex[j1[size_t(x)] + i0[size_t(x)]], p11 = tex[j1[size_t(x)] + i1[size_t(x)]];
      const uint32_t ia = wa[size_t(x)], ib = wb[size_t(x)];
      blendBgr(p00, p01, p10, p11, ia, ib, out + 3 * x);
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define JUSTASK_SKYBOX_AVX2 1
// Texels idx and idx + 1 of eight pixels: two 4-lane 64-bit gathers, split into the first
// and second texels (the second replaced by the first where `same`).
__attribute__((target("avx2"))) inline void pairGather(const int* tex, __m256i idx, __m256i same, __m256i& first,
                                                          __m256i& second) {
  const auto* base = reinterpret_cast<const long long*>(tex);
  const __m256 a = _mm256_castsi256_ps(_mm256_i32gather_epi64(base, _mm256_castsi256_si128(idx), 4));
  const __m256 b = _mm256_castsi256_ps(_mm256_i32gather_epi64(base, _mm256_extracti128_si256(idx, 1), 4));
  // a = f0 s0 f1 s1 | f2 s2 f3 s3, b = f4 s4 f5 s5 | f6 s6 f7 s7.
  first = _mm256_permute4x64_epi64(_mm256_castps_si256(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0))), 0xD8);
  second = _mm256_permute4x64_epi64(_mm256_castps_si256(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1))), 0xD8);
  second = _mm256_blendv_epi8(second, first, same);
}

// One channel group ((p >> shift) & mask) of four texels blended with weights w.., rounded.
__attribute__((target("avx2"))) inline __m256i blendChannels(__m256i p00, __m256i p01, __m256i p10, __m256i p11,
                                                             __m256i w00, __m256i w01, __m256i w10, __m256i w11,
                                                             __m256i mask, int shift, __m256i round) {
  const __m256i a = _mm256_mullo_epi32(_mm256_and_si256(_mm256_srli_epi32(p00, shift), mask), w00);
  const __m256i b = _mm256_mullo_epi32(_mm256_and_si256(_mm256_srli_epi32(p01, shift), mask), w01);
  const __m256i c = _mm256_mullo_epi32(_mm256_and_si256(_mm256_srli_epi32(p10, shift), mask), w10);
  const __m256i d = _mm256_mullo_epi32(_mm256_and_si256(_mm256_srli_epi32(p11, shift), mask), w11);
  return _mm256_srli_epi32(_mm256_add_epi32(_mm256_add_epi32(_mm256_add_epi32(a, b), _mm256_add_epi32(c, d)), round), 8);
}

// sampleRowsRgb eight pixels at a time with AVX2 (chosen at run time): the same float
// operations in the same order (target "avx2" without "fma", so nothing is contracted; the
// division is IEEE's as in the scalar loop), so the same pixels; the texel fetches as gathers
// from the six faces' one buffer. Pixels past the last multiple of 8 go through sampleRowsRgb.
__attribute__((target("avx2"))) void sampleRowsRgbAvx2(const SkyboxTextures& sky, const float* d0,
                                                        const float* ddx, const float* ddy, int width, int y0,
                                                        int y1, uint8_t* bgr) {
  const int n = sky.size;
  const float hn = 0.5f * float(n), c = hn - 0.5f;
  const __m256 vhn = _mm256_set1_ps(hn), vc = _mm256_set1_ps(c), one = _mm256_set1_ps(1.0f);
  const __m256 zero = _mm256_setzero_ps(), k256 = _mm256_set1_ps(256.0f), half = _mm256_set1_ps(0.5f);
  const __m256 absMask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
  const __m256 signBit = _mm256_castsi256_ps(_mm256_set1_epi32(int(0x80000000u)));
  const __m256 iota = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 ddx0 = _mm256_set1_ps(ddx[0]), ddx1 = _mm256_set1_ps(ddx[1]), ddx2 = _mm256_set1_ps(ddx[2]);
  const __m256i ione = _mm256_set1_epi32(1), itwo = _mm256_set1_epi32(2), ifour = _mm256_set1_epi32(4);
  const __m256i izero = _mm256_setzero_si256(), nm1 = _mm256_set1_epi32(n - 1), vn = _mm256_set1_epi32(n);
  const __m256i faceSize = _mm256_set1_epi32(n * n), i256 = _mm256_set1_epi32(256);
  const __m256i kRB = _mm256_set1_epi32(0x00FF00FF), kByte = _mm256_set1_epi32(0xFF);
  const __m256i roundRB = _mm256_set1_epi32(0x00800080), roundG = _mm256_set1_epi32(0x80);
  // Within each 128-bit half: the B, G, R bytes of its four pixels first (12 bytes).
  const __m256i pack = _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1,  //
                                        0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  const int* tex = reinterpret_cast<const int*>(sky.rgb.data());
  const int full = width & ~7;
  for (int y = y0; y < y1; ++y) {
    const float fy = float(y);
    const __m256 rowX = _mm256_set1_ps(d0[0] + fy * ddy[0]), rowY = _mm256_set1_ps(d0[1] + fy * ddy[1]);
    const __m256 rowZ = _mm256_set1_ps(d0[2] + fy * ddy[2]);
    uint8_t* out = bgr + size_t(y) * size_t(width) * 3;
    for (int x = 0; x < full; x += 8) {
      const __m256 fx = _mm256_add_ps(_mm256_set1_ps(float(x)), iota);
      const __m256 dx = _mm256_add_ps(rowX, _mm256_mul_ps(fx, ddx0));
      const __m256 dy = _mm256_add_ps(rowY, _mm256_mul_ps(fx, ddx1));
      const __m256 dz = _mm256_add_ps(rowZ, _mm256_mul_ps(fx, ddx2));
      const __m256 ax = _mm256_and_ps(dx, absMask), ay = _mm256_and_ps(dy, absMask), az = _mm256_and_ps(dz, absMask);
      const __m256 xm = _mm256_and_ps(_mm256_cmp_ps(ax, ay, _CMP_GE_OQ), _mm256_cmp_ps(ax, az, _CMP_GE_OQ));
      const __m256 ym = _mm256_andnot_ps(xm, _mm256_cmp_ps(ay, az, _CMP_GE_OQ));
      const __m256 ma = _mm256_blendv_ps(_mm256_blendv_ps(az, ay, ym), ax, xm);
      const __m256 ndx = _mm256_xor_ps(dx, signBit), ndy = _mm256_xor_ps(dy, signBit);
      const __m256 ndz = _mm256_xor_ps(dz, signBit);
      const __m256 sx = _mm256_blendv_ps(dz, ndz, _mm256_cmp_ps(dx, zero, _CMP_GT_OQ));  // dx > 0 ? -dz : dz
      const __m256 sz = _mm256_blendv_ps(ndx, dx, _mm256_cmp_ps(dz, zero, _CMP_GT_OQ));  // dz > 0 ? dx : -dx
      const __m256 ty = _mm256_blendv_ps(ndz, dz, _mm256_cmp_ps(dy, zero, _CMP_GT_OQ));  // dy > 0 ? dz : -dz
      const __m256 sc = _mm256_blendv_ps(_mm256_blendv_ps(sz, dx, ym), sx, xm);
      const __m256 tc = _mm256_blendv_ps(ndy, ty, ym);
      const __m256i xmi = _mm256_castps_si256(xm), ymi = _mm256_castps_si256(ym);
      const __m256i fX = _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps(dx, zero, _CMP_LE_OQ)), ione);
      const __m256i fY =
          _mm256_add_epi32(itwo, _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps(dy, zero, _CMP_LE_OQ)), ione));
      const __m256i fZ =
          _mm256_add_epi32(ifour, _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps(dz, zero, _CMP_LE_OQ)), ione));
      const __m256i face = _mm256_blendv_epi8(_mm256_blendv_epi8(fZ, fY, ymi), fX, xmi);
      const __m256 k = _mm256_div_ps(vhn, ma);
      const __m256 u = _mm256_add_ps(_mm256_mul_ps(sc, k), vc), v = _mm256_add_ps(_mm256_mul_ps(tc, k), vc);
      const __m256i iu = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(u, one)), ione);
      const __m256i iv = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(v, one)), ione);
      const __m256i ia =
          _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(_mm256_sub_ps(u, _mm256_cvtepi32_ps(iu)), k256), half));
      const __m256i ib =
          _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(_mm256_sub_ps(v, _mm256_cvtepi32_ps(iv)), k256), half));
      const __m256i i0 = _mm256_max_epi32(iu, izero), i1 = _mm256_min_epi32(_mm256_add_epi32(iu, ione), nm1);
      const __m256i base = _mm256_mullo_epi32(face, faceSize);
      const __m256i r0 = _mm256_add_epi32(base, _mm256_mullo_epi32(_mm256_max_epi32(iv, izero), vn));
      const __m256i r1 = _mm256_add_epi32(base, _mm256_mullo_epi32(_mm256_min_epi32(_mm256_add_epi32(iv, ione), nm1), vn));
      // Texels i0 and i0 + 1 of a row in one 64-bit fetch (half the gathered elements); where
      // the column is clamped (i1 == i0, at a face's edge) the second is the first.
      const __m256i edge = _mm256_cmpeq_epi32(i0, i1);
      __m256i p00, p01, p10, p11;
      pairGather(tex, _mm256_add_epi32(r0, i0), edge, p00, p01);
      pairGather(tex, _mm256_add_epi32(r1, i0), edge, p10, p11);
      // blendBgr's fixed point, eight pixels at once.
      const __m256i nia = _mm256_sub_epi32(i256, ia), nib = _mm256_sub_epi32(i256, ib);
      const __m256i w00 = _mm256_srli_epi32(_mm256_mullo_epi32(nia, nib), 8);
      const __m256i w01 = _mm256_srli_epi32(_mm256_mullo_epi32(ia, nib), 8);
      const __m256i w10 = _mm256_srli_epi32(_mm256_mullo_epi32(nia, ib), 8);
      const __m256i w11 = _mm256_sub_epi32(_mm256_sub_epi32(_mm256_sub_epi32(i256, w00), w01), w10);
      const __m256i rb = _mm256_and_si256(
          blendChannels(p00, p01, p10, p11, w00, w01, w10, w11, kRB, 0, roundRB), kRB);
      const __m256i g = blendChannels(p00, p01, p10, p11, w00, w01, w10, w11, kByte, 8, roundG);
      // B | G << 8 | R << 16: the bytes B, G, R (and one spare) of each pixel in memory order.
      const __m256i px = _mm256_or_si256(_mm256_or_si256(_mm256_srli_epi32(rb, 16), _mm256_slli_epi32(g, 8)),
                                         _mm256_slli_epi32(_mm256_and_si256(rb, kByte), 16));
      const __m256i packed = _mm256_shuffle_epi8(px, pack);
      const __m128i lo = _mm256_castsi256_si128(packed), hi = _mm256_extracti128_si256(packed, 1);
      uint8_t* o = out + 3 * size_t(x);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(o), lo);  // 12 bytes and 4 that hi overwrites
      _mm_storel_epi64(reinterpret_cast<__m128i*>(o + 12), hi);
      const int last = _mm_extract_epi32(hi, 2);
      std::memcpy(o + 20, &last, 4);
    }
  }
  if (full < width) sampleRowsRgb(sky, d0, ddx, ddy, width, y0, y1, bgr, full);
}

bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#endif

// Rows [y0, y1) of a view whose texture-space ray at pixel (x, y) is d0 + x dx + y dy.
void sampleRows(const SkyboxTextures& sky, const float* d0, const float* ddx, const float* ddy, int width, int y0,
                int y1, uint8_t* bgr, uint16_t* depth) {
  const int n = sky.size, nd = sky.depthSize;
  for (int y = y0; y < y1; ++y) {
    const float fy = float(y);
    const float rowX = d0[0] + fy * ddy[0], rowY = d0[1] + fy * ddy[1], rowZ = d0[2] + fy * ddy[2];
    uint8_t* out = bgr + size_t(y) * size_t(width) * 3;
    for (int x = 0; x < width; ++x) {
      const float fx = float(x);
      const float dx = rowX + fx * ddx[0], dy = rowY + fx * ddx[1], dz = rowZ + fx * ddx[2];
      const Tap t = lookup(dx, dy, dz, n);
      const uint32_t* tex = sky.rgbFace(t.face);
      const uint32_t p00 = tex[size_t(t.j0) * size_t(n) + size_t(t.i0)];
      const uint32_t p01 = tex[size_t(t.j0) * size_t(n) + size_t(t.i1)];
      const uint32_t p10 = tex[size_t(t.j1) * size_t(n) + size_t(t.i0)];
      const uint32_t p11 = tex[size_t(t.j1) * size_t(n) + size_t(t.i1)];
      const uint32_t ia = uint32_t(t.a * 256.0f + 0.5f), ib = uint32_t(t.b * 256.0f + 0.5f);  // 0..256
      blendBgr(p00, p01, p10, p11, ia, ib, out + 3 * x);
      if (depth) {
        const Tap q = nd == n ? t : lookup(dx, dy, dz, nd);
        const uint16_t* dt = sky.depth[size_t(q.face)].data();
        const float v = (1 - q.a) * (1 - q.b) * dt[size_t(q.j0) * size_t(nd) + size_t(q.i0)] +
                        q.a * (1 - q.b) * dt[size_t(q.j0) * size_t(nd) + size_t(q.i1)] +
                        (1 - q.a) * q.b * dt[size_t(q.j1) * size_t(nd) + size_t(q.i0)] +
                        q.a * q.b * dt[size_t(q.j1) * size_t(nd) + size_t(q.i1)];
        // MatterSim's shader: euclidean * cos(angle to the optical axis) = z-depth.
        const float scale = 1.0f / std::sqrt(dx * dx + dy * dy + dz * dz);
        depth[size_t(y) * size_t(width) + size_t(x)] = uint16_t(std::min(65535.0f, v * scale + 0.5f));
      }
    }
  }
}

}  // namespace

void renderSkyboxView(const SkyboxTextures& sky, double heading, double elevation, int width, int height,
                      double vfov, uint8_t* bgr, uint16_t* depth, int threads) {
  RenderSettings s;
  s.width = width;
  s.height = height;
  s.vfov = vfov;
  s.validate();
  if (sky.size <= 0) throw InvalidArgument("skybox has no RGB faces");
  if (depth && !sky.hasDepth()) throw InvalidArgument("depth requested from a skybox loaded without depth");
  // Pixel rays are linear in the pixel position: ray(x, y) = r0 + x rx + y ry (pixel centres).
  const CameraBasis basis = cameraBasis(heading, elevation);
  const auto r0 = pixelRay(basis, s, 0.5, 0.5);
  const auto r1 = pixelRay(basis, s, 1.5, 0.5);
  const auto r2 = pixelRay(basis, s, 0.5, 1.5);
  // Texture direction of world direction w: d = -R^T w.
  auto toTexture = [&](const Eigen::Vector3d& w) -> Eigen::Vector3d { return -(sky.rotation.transpose() * w); };
  const auto d0 = toTexture(r0);
  const auto dr1 = toTexture(r1), dr2 = toTexture(r2);
  const double dxs[3] = {dr1[0] - d0[0], dr1[1] - d0[1], dr1[2] - d0[2]};
  const double dys[3] = {dr2[0] - d0[0], dr2[1] - d0[1], dr2[2] - d0[2]};
  const float fd0[3] = {float(d0[0]), float(d0[1]), float(d0[2])};
  const float fdx[3] = {float(dxs[0]), float(dxs[1]), float(dxs[2])};
  const float fdy[3] = {float(dys[0]), float(dys[1]), float(dys[2])};
  auto rows = [&](int y0, int y1) {
    if (depth) sampleRows(sky, fd0, fdx, fdy, width, y0, y1, bgr, depth);
#ifdef JUSTASK_SKYBOX_AVX2
    // Gather indices are int32: the six faces must fit (faces up to 18,918 pixels a side).
    // The pair fetches need the spare texel after the last face.
    else if (cpuHasAvx2() && 6.0 * double(sky.size) * double(sky.size) < 2147483647.0 &&
             sky.rgb.size() > 6 * size_t(sky.size) * size_t(sky.size))
      sampleRowsRgbAvx2(sky, fd0, fdx, fdy, width, y0, y1, bgr);
#endif
    else sampleRowsRgb(sky, fd0, fdx, fdy, width, y0, y1, bgr);
  };
  // Rows in a few threads (the pixels are independent); small images in this one.
  if (threads <= 0) threads = availableCores();
  const int parts = std::min(std::min(threads, 8), std::max(1, width * height / 32768));
  if (parts <= 1) {
    rows(0, height);
    return;
  }
  std::vector<std::thread> pool;
  for (int k = 1; k < parts; ++k) pool.emplace_back(rows, height * k / parts, height * (k + 1) / parts);
  rows(0, height / parts);
  for (auto& t : pool) t.join();
}

}  // namespace justask::renderer
