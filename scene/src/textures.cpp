#include "textures.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "random.h"

namespace justask::scene {

namespace {

constexpr float kPi = 3.14159265358979f;

struct Rgb {
  float r = 0, g = 0, b = 0;
};
Rgb operator*(const Rgb& c, float s) { return {c.r * s, c.g * s, c.b * s}; }
Rgb operator+(const Rgb& a, const Rgb& b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }
Rgb mix(const Rgb& a, const Rgb& b, float t) { return a * (1.0f - t) + b * t; }

// HSV (all in [0, 1]) to RGB.
Rgb hsv(float h, float s, float v) {
  h = h - std::floor(h);
  const float c = v * s, hp = h * 6.0f, x = c * (1.0f - std::abs(std::fmod(hp, 2.0f) - 1.0f)), m = v - c;
  Rgb o;
  if (hp < 1) o = {c, x, 0};
  else if (hp < 2) o = {x, c, 0};
  else if (hp < 3) o = {0, c, x};
  else if (hp < 4) o = {0, x, c};
  else if (hp < 5) o = {x, 0, c};
  else o = {c, 0, x};
  return {o.r + m, o.g + m, o.b + m};
}

uint32_t hash3(uint32_t x, uint32_t y, uint32_t seed) {
  uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}
float hashF(uint32_t x, uint32_t y, uint32_t seed) { return float(hash3(x, y, seed) >> 8) * (1.0f / 16777216.0f); }

int wrap(int i, int n) { return ((i % n) + n) % n; }
float smooth(float t) { return t * t * (3.0f - 2.0f * t); }
float fract(float x) { return x - std::floor(x); }

// Value noise over the unit square with px x py lattice cells: periodic, so seamless.
struct Noise {
  uint32_t seed = 0;
  /// Noise in [0, 1] at (u, v) (texture coordinates, period 1).
  float at(float u, float v, int px, int py) const {
    const float x = u * float(px), y = v * float(py);
    const int ix = int(std::floor(x)), iy = int(std::floor(y));
    const float fx = smooth(x - float(ix)), fy = smooth(y - float(iy));
    const uint32_t x0 = uint32_t(wrap(ix, px)), x1 = uint32_t(wrap(ix + 1, px));
    const uint32_t y0 = uint32_t(wrap(iy, py)), y1 = uint32_t(wrap(iy + 1, py));
    const float a = hashF(x0, y0, seed), b = hashF(x1, y0, seed), c = hashF(x0, y1, seed), d = hashF(x1, y1, seed);
    return (a + (b - a) * fx) * (1.0f - fy) + (c + (d - c) * fx) * fy;
  }
  /// Fractal sum of `octaves` octaves, base periods (px, py) doubling each octave, in [0, 1].
  float fbm(float u, float v, int px, int py, int octaves) const {
    float sum = 0, norm = 0, amp = 1;
    for (int o = 0; o < octaves; ++o) {
      sum += amp * Noise{seed + uint32_t(o) * 7919u}.at(u, v, px << o, py << o);
      norm += amp;
      amp *= 0.5f;
    }
    return sum / norm;
  }
};

class Image {
 public:
  Image(int size, const std::string& name) : t_(std::make_shared<Texture>()) {
    t_->name = name;
    t_->width = t_->height = size;
    t_->rgb.assign(size_t(size) * size_t(size) * 3, 0);
  }
  int size() const { return t_->width; }
  void set(int x, int y, const Rgb& c) {
    uint8_t* p = &t_->rgb[(size_t(y) * size_t(t_->width) + size_t(x)) * 3];
    p[0] = toByte(c.r);
    p[1] = toByte(c.g);
    p[2] = toByte(c.b);
  }
  /// Calls f(x, y, u, v) -> Rgb for every pixel (u, v = pixel centre / size).
  template <typename F>
  std::shared_ptr<Texture> fill(F&& f) {
    const int n = size();
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) set(x, y, f(x, y, (float(x) + 0.5f) / float(n), (float(y) + 0.5f) / float(n)));
    }
    return t_;
  }

 private:
  static uint8_t toByte(float v) { return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }
  std::shared_ptr<Texture> t_;
};

// Pixel noise in [-1, 1] that repeats with the texture (integer pixel coordinates).
float grain(int x, int y, uint32_t seed) { return 2.0f * hashF(uint32_t(x), uint32_t(y), seed) - 1.0f; }

Rgb woodColor(std::mt19937_64& rng) {
  return hsv(uniform24(rng, 0.05f, 0.1f), uniform24(rng, 0.4f, 0.7f), uniform24(rng, 0.3f, 0.82f));
}

// Wood grain along u: rings across v, distorted by noise, plus fine streaks along the grain.
Rgb woodAt(float u, float v, int x, int y, const Rgb& base, int rings, float distortion, const Noise& n,
           uint32_t seed) {
  const Rgb dark = base * 0.62f;
  const float t = v * float(rings) + distortion * (n.fbm(u, v, 2, 6, 3) - 0.5f) * 4.0f;
  const float ring = std::pow(0.5f + 0.5f * std::sin(2.0f * kPi * t), 3.0f);
  const float streak = Noise{n.seed + 101u}.at(u, v, 4, 96) - 0.5f;
  return mix(base, dark, 0.55f * ring) * (0.94f + 0.16f * streak + 0.025f * grain(x, y, seed));
}

std::shared_ptr<Texture> woodTexture(std::mt19937_64& rng, int size, const Rgb& base) {
  const int rings = uniformInt(rng, 5, 12);
  const float distortion = uniform24(rng, 0.25f, 0.7f);
  const Noise n{seed32(rng)};
  const uint32_t s = seed32(rng);
  return Image(size, "wood").fill([&](int x, int y, float u, float v) {
    return woodAt(u, v, x, y, base, rings, distortion, n, s);
  });
}

std::shared_ptr<Texture> plankTexture(std::mt19937_64& rng, int size, const Rgb& base) {
  const int planks = uniformInt(rng, 4, 7);  // 1 m / planks wide
  struct Plank {
    float shade, joint;
    Noise noise;
    int rings;
  };
  std::vector<Plank> p;
  for (int k = 0; k < planks; ++k) {
    p.push_back({uniform24(rng, 0.84f, 1.12f), unit24(rng), Noise{seed32(rng)}, uniformInt(rng, 2, 4)});
  }
  const float distortion = uniform24(rng, 0.2f, 0.5f);
  const uint32_t s = seed32(rng);
  const float px = 1.0f / float(size);
  return Image(size, "planks").fill([&](int x, int y, float u, float v) {
    const float pv = v * float(planks);
    const int k = std::min(planks - 1, int(pv));
    const Plank& pl = p[size_t(k)];
    Rgb c = woodAt(fract(u + pl.joint), pv - float(k), x, y, base * pl.shade, pl.rings, distortion, pl.noise, s);
    const float edge = std::min(pv - float(k), float(k + 1) - pv) / float(planks);  // to the plank seam
    const float du = std::abs(fract(u - pl.joint + 0.5f) - 0.5f);                   // to the butt joint
    if (edge < 1.2f * px || du < 0.8f * px) c = c * 0.5f;
    return c;
  });
}

std::shared_ptr<Texture> tileTexture(std::mt19937_64& rng, int size, int tiles, const Rgb& base, const Rgb& grout,
                                     bool checker) {
  const Rgb second = checker ? base * 0.35f + Rgb{0.05f, 0.05f, 0.05f} : base;
  const float groutPx = std::max(1.5f, uniform24(rng, 1.5f, 3.0f) * float(size) / 256.0f);
  std::vector<float> shade;
  for (int k = 0; k < tiles * tiles; ++k) shade.push_back(uniform24(rng, 0.95f, 1.04f));
  const Noise n{seed32(rng)};
  const uint32_t s = seed32(rng);
  const float tilePx = float(size) / float(tiles);
  return Image(size, "tile").fill([&](int x, int y, float u, float v) {
    const int tx = std::min(tiles - 1, int(u * float(tiles))), ty = std::min(tiles - 1, int(v * float(tiles)));
    const float lx = (float(x) + 0.5f) - float(tx) * tilePx, ly = (float(y) + 0.5f) - float(ty) * tilePx;
    const float d = std::min(std::min(lx, tilePx - lx), std::min(ly, tilePx - ly));  // px to the tile edge
    if (d < groutPx * 0.5f) return grout * (0.95f + 0.05f * grain(x, y, s));
    Rgb c = ((tx + ty) % 2 == 1) ? second : base;
    c = c * shade[size_t(ty * tiles + tx)] * (0.97f + 0.06f * n.fbm(u, v, 4, 4, 3) + 0.012f * grain(x, y, s));
    if (d < groutPx * 0.5f + 2.0f) c = c * 0.93f;  // bevel
    return c;
  });
}

std::shared_ptr<Texture> carpetTexture(std::mt19937_64& rng, int size, const Rgb& base) {
  const Noise n{seed32(rng)};
  const uint32_t s = seed32(rng);
  const float mottle = uniform24(rng, 0.06f, 0.14f);
  return Image(size, "carpet").fill([&](int x, int y, float u, float v) {
    const float loops = 0.5f + 0.5f * std::sin(2.0f * kPi * (u + v) * float(size / 4));
    return base * (0.9f + mottle * (n.fbm(u, v, 4, 4, 4) - 0.5f) * 2.0f + 0.1f * grain(x, y, s) + 0.03f * loops);
  });
}

std::shared_ptr<Texture> paintTexture(std::mt19937_64& rng, int size, const Rgb& base) {
  const Noise n{seed32(rng)};
  const uint32_t s = seed32(rng);
  return Image(size, "paint").fill([&](int x, int y, float u, float v) {
    return base * (0.985f + 0.03f * n.fbm(u, v, 3, 3, 4) + 0.006f * grain(x, y, s));
  });
}

std::shared_ptr<Texture> fabricTexture(std::mt19937_64& rng, int size, const Rgb& base) {
  const int thread = size >= 256 ? uniformInt(rng, 1, 2) * 4 : std::max(2, size / 64);  // px
  const Rgb weft = (unit24(rng) < 0.4f) ? hsv(unit24(rng), uniform24(rng, 0.2f, 0.5f), uniform24(rng, 0.3f, 0.8f)) : base * 0.82f;
  const bool stripes = unit24(rng) < 0.3f;
  const int stripePeriod = uniformInt(rng, 2, 4);  // stripes per texture
  const Rgb stripe = hsv(unit24(rng), uniform24(rng, 0.2f, 0.6f), uniform24(rng, 0.3f, 0.9f));
  const Noise n{seed32(rng)};
  const uint32_t s = seed32(rng);
  const int t = thread;
  return Image(size, "fabric").fill([&](int x, int y, float u, float v) {
    const bool warpUp = ((x / t) + (y / t)) % 2 == 0;
    const float along = warpUp ? float(x % t) : float(y % t);
    const float profile = 0.8f + 0.2f * std::sin(kPi * (along + 0.5f) / float(t));
    Rgb c = warpUp ? base : weft;
    if (stripes && fract(v * float(stripePeriod)) < 0.18f) c = stripe;
    return c * profile * (0.96f + 0.08f * n.fbm(u, v, 8, 8, 2) + 0.03f * grain(x, y, s));
  });
}

std::shared_ptr<Texture> marbleTexture(std::mt19937_64& rng, int size, const Rgb& base, const Rgb& vein) {
  const int fx = uniformInt(rng, 1, 2), fy = uniformInt(rng, 0, 2);
  const float turbulence = uniform24(rng, 0.8f, 1.6f), sharp = uniform24(rng, 6.0f, 18.0f);
  const Noise n{seed32(rng)}, n2{seed32(rng)};
  const uint32_t s = seed32(rng);
  return Image(size, "marble").fill([&](int x, int y, float u, float v) {
    const float t = float(fx) * u + float(fy) * v + turbulence * n.fbm(u, v, 3, 3, 5);
    const float v1 = std::pow(1.0f - std::abs(std::sin(2.0f * kPi * t)), sharp);
    const float t2 = float(fy + 1) * u - float(fx) * v + 1.3f * n2.fbm(u, v, 4, 4, 4);
    const float v2 = std::pow(1.0f - std::abs(std::sin(4.0f * kPi * t2)), sharp * 2.0f);
    const Rgb c = base * (0.95f + 0.08f * n2.fbm(u, v, 6, 6, 3) + 0.01f * grain(x, y, s));
    return mix(c, vein, std::min(1.0f, 0.85f * v1 + 0.45f * v2));
  });
}

std::shared_ptr<Texture> brickTexture(std::mt19937_64& rng, int size, const Rgb& base) {
  const int rows = 2 * uniformInt(rng, 6, 8), perRow = 4;  // bricks about 0.25 m x 0.07 m
  const Rgb mortar = hsv(0.08f, 0.08f, uniform24(rng, 0.55f, 0.8f));
  std::vector<float> shade;
  for (int k = 0; k < rows * perRow; ++k) shade.push_back(uniform24(rng, 0.78f, 1.15f));
  const Noise n{seed32(rng)};
  const uint32_t s = seed32(rng);
  const float rowPx = float(size) / float(rows), brickPx = float(size) / float(perRow);
  const float mortarPx = std::max(1.5f, 3.0f * float(size) / 256.0f);
  return Image(size, "brick").fill([&](int x, int y, float u, float v) {
    const int row = std::min(rows - 1, int(v * float(rows)));
    const float shifted = fract(u + (row % 2 == 1 ? 0.5f / float(perRow) : 0.0f));
    const int col = std::min(perRow - 1, int(shifted * float(perRow)));
    const float ly = (float(y) + 0.5f) - float(row) * rowPx;
    const float lx = shifted * float(size) - float(col) * brickPx;
    const float d = std::min(std::min(lx, brickPx - lx), std::min(ly, rowPx - ly));
    if (d < mortarPx * 0.5f) return mortar * (0.9f + 0.1f * grain(x, y, s));
    return base * shade[size_t(row * perRow + col)] * (0.88f + 0.2f * n.fbm(u, v, 8, 8, 3) + 0.06f * grain(x, y, s));
  });
}

std::shared_ptr<Texture> paintingTexture(std::mt19937_64& rng, int size) {
  const float hue = unit24(rng);
  std::vector<Rgb> palette;
  for (int k = 0; k < 5; ++k) {
    palette.push_back(hsv(hue + uniform24(rng, -0.25f, 0.25f) + (k % 2) * 0.5f, uniform24(rng, 0.3f, 0.9f), uniform24(rng, 0.25f, 0.95f)));
  }
  const int style = uniformInt(rng, 0, 2);
  const Noise n{seed32(rng)};
  if (style == 0) {  // landscape: sky, sun, hills, ground
    const float sunX = uniform24(rng, 0.15f, 0.85f), sunY = uniform24(rng, 0.12f, 0.35f), sunR = uniform24(rng, 0.05f, 0.1f);
    float amp[3], freq[3], phase[3];
    for (int k = 0; k < 3; ++k) {
      amp[k] = uniform24(rng, 0.03f, 0.1f);
      freq[k] = uniform24(rng, 1.0f, 4.0f);
      phase[k] = uniform24(rng, 0.0f, 6.28f);
    }
    const Rgb sky0 = hsv(uniform24(rng, 0.5f, 0.65f), uniform24(rng, 0.2f, 0.6f), uniform24(rng, 0.7f, 1.0f));
    const Rgb sky1 = hsv(uniform24(rng, 0.0f, 0.15f), uniform24(rng, 0.2f, 0.6f), uniform24(rng, 0.7f, 1.0f));
    const Rgb sun = hsv(uniform24(rng, 0.1f, 0.16f), 0.6f, 1.0f);
    return Image(size, "painting").fill([&](int, int, float u, float v) {
      // v = 0 is the top row.
      for (int k = 2; k >= 0; --k) {
        const float horizon = 0.5f + 0.12f * float(2 - k) + amp[k] * std::sin(freq[k] * 6.28f * u + phase[k]);
        if (v > horizon) return palette[size_t(k + 1)] * (0.8f + 0.3f * n.fbm(u, v, 6, 6, 3));
      }
      const float du = u - sunX, dv = v - sunY;
      if (du * du + dv * dv < sunR * sunR) return sun;
      return mix(sky0, sky1, v * 1.6f) * (0.95f + 0.1f * n.fbm(u, v, 3, 3, 3));
    });
  }
  if (style == 1) {  // colour field: soft horizontal blocks
    const int blocks = uniformInt(rng, 2, 3);
    const Rgb bg = palette[0] * 0.6f;
    return Image(size, "painting").fill([&](int, int, float u, float v) {
      const float margin = 0.08f;
      const float bh = (1.0f - margin * float(blocks + 1)) / float(blocks);
      Rgb c = bg;
      for (int b = 0; b < blocks; ++b) {
        const float top = margin + float(b) * (bh + margin);
        const float inside = std::min(std::min(u - margin, 1.0f - margin - u), std::min(v - top, top + bh - v));
        if (inside > 0) c = mix(bg, palette[size_t(b + 1)], std::min(1.0f, inside * 30.0f));
      }
      return c * (0.9f + 0.2f * n.fbm(u, v, 8, 8, 3));
    });
  }
  // Abstract: circles and rectangles on a gradient.
  struct Shape {
    bool circle;
    float x, y, a, b;
    Rgb c;
  };
  std::vector<Shape> shapes;
  const int count = uniformInt(rng, 4, 10);
  for (int k = 0; k < count; ++k) {
    shapes.push_back({unit24(rng) < 0.5f, unit24(rng), unit24(rng), uniform24(rng, 0.05f, 0.3f), uniform24(rng, 0.05f, 0.3f),
                      palette[size_t(uniformInt(rng, 1, 4))]});
  }
  return Image(size, "painting").fill([&](int, int, float u, float v) {
    Rgb c = mix(palette[0], palette[0] * 0.5f, v);
    for (const auto& s : shapes) {
      const float dx = u - s.x, dy = v - s.y;
      const bool in = s.circle ? dx * dx + dy * dy < s.a * s.a : std::abs(dx) < s.a && std::abs(dy) < s.b;
      if (in) c = s.c;
    }
    return c * (0.92f + 0.16f * n.fbm(u, v, 8, 8, 2));
  });
}

Rgb tileColor(std::mt19937_64& rng) {
  static const Rgb kTiles[] = {{0.92f, 0.92f, 0.9f}, {0.85f, 0.8f, 0.7f},  {0.6f, 0.68f, 0.74f},
                               {0.7f, 0.42f, 0.3f},  {0.55f, 0.66f, 0.58f}, {0.35f, 0.36f, 0.38f},
                               {0.8f, 0.86f, 0.9f},  {0.9f, 0.85f, 0.78f}};
  const Rgb c = kTiles[uniformInt(rng, 0, 7)];
  return c * uniform24(rng, 0.9f, 1.05f);
}

std::shared_ptr<Texture> makeMutable(TextureKind kind, std::mt19937_64& rng, int size) {
  switch (kind) {
    case TextureKind::Wood:
      return woodTexture(rng, size, woodColor(rng));
    case TextureKind::WoodPlanks:
      return plankTexture(rng, size, woodColor(rng));
    case TextureKind::Tile: {
      const Rgb base = tileColor(rng);
      const Rgb grout = hsv(0.1f, 0.05f, uniform24(rng, 0.35f, 0.85f));
      const int tiles = 2 * uniformInt(rng, 1, 3);
      return tileTexture(rng, size, tiles, base, grout, unit24(rng) < 0.25f);
    }
    case TextureKind::Carpet:
      return carpetTexture(rng, size, hsv(unit24(rng), uniform24(rng, 0.08f, 0.4f), uniform24(rng, 0.3f, 0.7f)));
    case TextureKind::Paint:
      return paintTexture(rng, size, hsv(unit24(rng), uniform24(rng, 0.03f, 0.3f), uniform24(rng, 0.7f, 0.95f)));
    case TextureKind::Fabric:
      return fabricTexture(rng, size, hsv(unit24(rng), uniform24(rng, 0.15f, 0.6f), uniform24(rng, 0.25f, 0.85f)));
    case TextureKind::Marble: {
      const bool dark = unit24(rng) < 0.25f;
      const Rgb base = dark ? hsv(unit24(rng), uniform24(rng, 0.0f, 0.3f), uniform24(rng, 0.12f, 0.3f))
                            : hsv(uniform24(rng, 0.05f, 0.15f), uniform24(rng, 0.0f, 0.1f), uniform24(rng, 0.82f, 0.95f));
      const Rgb vein = dark ? base * 2.2f + Rgb{0.12f, 0.12f, 0.12f}
                            : hsv(uniform24(rng, 0.0f, 0.6f), uniform24(rng, 0.0f, 0.2f), uniform24(rng, 0.3f, 0.55f));
      return marbleTexture(rng, size, base, vein);
    }
    case TextureKind::Brick:
      return brickTexture(rng, size, hsv(uniform24(rng, 0.0f, 0.06f), uniform24(rng, 0.45f, 0.7f), uniform24(rng, 0.4f, 0.65f)));
    case TextureKind::Painting:
      return paintingTexture(rng, size);
  }
  return paintTexture(rng, size, Rgb{0.8f, 0.8f, 0.8f});
}

}  // namespace

std::shared_ptr<const Texture> makeTexture(TextureKind kind, std::mt19937_64& rng, int size) {
  return makeMutable(kind, rng, std::max(8, size));
}

HouseStyle makeHouseStyle(std::mt19937_64& rng, MeshBuilder& mb) {
  HouseStyle st;
  auto textured = [&](const std::string& name, std::shared_ptr<Texture> t) {
    t->name = name;
    Material m;
    m.name = name;
    m.diffuse = meanColor(*t);
    m.texture = mb.addTexture(std::move(t));
    return mb.addMaterial(m);
  };
  // A material that reuses the texture of another.
  auto sharing = [&](const std::string& name, int material) {
    Material m = mb.scene().materials[size_t(material)];
    m.name = name;
    return mb.addMaterial(m);
  };
  auto flat = [&](const std::string& name, const Rgb& c) {
    Material m;
    m.name = name;
    m.diffuse = {std::clamp(c.r, 0.0f, 1.0f), std::clamp(c.g, 0.0f, 1.0f), std::clamp(c.b, 0.0f, 1.0f)};
    return mb.addMaterial(m);
  };
  const int n = 256;

  // Floors.
  st.floorWood = textured("floor_wood", plankTexture(rng, n, woodColor(rng)));
  st.floorTile = textured("floor_tile", makeMutable(TextureKind::Tile, rng, n));
  st.floorCarpet = textured("floor_carpet", makeMutable(TextureKind::Carpet, rng, n));
  st.floorMarble = textured("floor_marble", makeMutable(TextureKind::Marble, rng, n));
  // Walls: three paints of one palette family, plus a tiled bathroom wall.
  const float wallHue = unit24(rng);
  for (int k = 0; k < 3; ++k) {
    const Rgb c = hsv(wallHue + uniform24(rng, -0.12f, 0.12f) + (k == 2 ? 0.5f : 0.0f), uniform24(rng, 0.04f, 0.32f),
                      uniform24(rng, 0.68f, 0.94f));
    st.wallPaints.push_back(textured("wall_paint_" + std::to_string(k), paintTexture(rng, n, c)));
  }
  {
    const Rgb base = tileColor(rng);
    const Rgb grout = hsv(0.1f, 0.04f, uniform24(rng, 0.6f, 0.9f));
    st.bathroomWallTile = textured("wall_tile", tileTexture(rng, n, uniformInt(rng, 4, 6), base, grout, false));
  }
  st.ceiling = textured("ceiling", paintTexture(rng, n, hsv(uniform24(rng, 0.08f, 0.15f), uniform24(rng, 0.0f, 0.05f), 0.93f)));
  // Furniture woods (doors reuse them).
  const Rgb light = hsv(uniform24(rng, 0.07f, 0.11f), uniform24(rng, 0.35f, 0.55f), uniform24(rng, 0.65f, 0.85f));
  const Rgb dark = hsv(uniform24(rng, 0.03f, 0.08f), uniform24(rng, 0.45f, 0.7f), uniform24(rng, 0.22f, 0.42f));
  st.lightWood = textured("light_wood", woodTexture(rng, n, light));
  st.darkWood = textured("dark_wood", woodTexture(rng, n, dark));
  const bool paintedDoors = unit24(rng) < 0.4f;
  const Rgb trim = hsv(uniform24(rng, 0.0f, 1.0f), uniform24(rng, 0.0f, 0.08f), uniform24(rng, 0.82f, 0.96f));
  st.door = paintedDoors ? flat("door", trim) : sharing("door", unit24(rng) < 0.5f ? st.lightWood : st.darkWood);
  st.doorFrame = unit24(rng) < 0.6f ? flat("door_frame", trim) : sharing("door_frame", st.darkWood);
  st.windowGlass = flat("window_glass", {0.62f, 0.72f, 0.78f});
  st.windowFrame = flat("window_frame", unit24(rng) < 0.7f ? trim : Rgb{0.2f, 0.2f, 0.22f});
  st.stairs = sharing("stairs", unit24(rng) < 0.5f ? st.floorWood : st.darkWood);
  st.railing = unit24(rng) < 0.5f ? flat("railing", {0.15f, 0.15f, 0.16f}) : sharing("railing", st.darkWood);
  // Fabrics.
  for (int k = 0; k < 3; ++k) {
    st.fabrics.push_back(textured("fabric_" + std::to_string(k), makeMutable(TextureKind::Fabric, rng, n)));
  }
  st.bedding = textured("bedding", fabricTexture(rng, n, hsv(unit24(rng), uniform24(rng, 0.0f, 0.2f), uniform24(rng, 0.8f, 0.96f))));
  st.counterTop = textured("counter_top", makeMutable(TextureKind::Marble, rng, n));
  st.brick = textured("brick", makeMutable(TextureKind::Brick, rng, n));
  for (int k = 0; k < 2; ++k) {
    st.pictures.push_back(textured("picture_" + std::to_string(k), paintingTexture(rng, 128)));
  }
  // Flat materials.
  st.metal = flat("metal", Rgb{0.62f, 0.63f, 0.65f} * uniform24(rng, 0.85f, 1.1f));
  st.ceramic = flat("ceramic", {0.93f, 0.93f, 0.92f});
  st.mirror = flat("mirror", {0.78f, 0.82f, 0.85f});
  st.screen = flat("screen", {0.04f, 0.04f, 0.05f});
  st.plant = flat("plant", hsv(uniform24(rng, 0.24f, 0.36f), uniform24(rng, 0.5f, 0.75f), uniform24(rng, 0.3f, 0.55f)));
  st.pot = flat("pot", unit24(rng) < 0.5f ? hsv(uniform24(rng, 0.02f, 0.07f), 0.6f, 0.6f) : hsv(unit24(rng), 0.2f, 0.8f));
  st.towel = flat("towel", hsv(unit24(rng), uniform24(rng, 0.1f, 0.5f), uniform24(rng, 0.6f, 0.95f)));
  st.lamp = flat("lamp", {1.0f, 0.95f, 0.82f});
  for (int k = 0; k < 4; ++k) {
    st.accents.push_back(flat("accent_" + std::to_string(k), hsv(unit24(rng), uniform24(rng, 0.3f, 0.8f), uniform24(rng, 0.3f, 0.85f))));
  }
  st.paintedWood = flat("painted_wood", hsv(uniform24(rng, 0.0f, 1.0f), uniform24(rng, 0.0f, 0.15f), uniform24(rng, 0.75f, 0.95f)));
  st.soil = flat("soil", {0.2f, 0.14f, 0.09f});
  return st;
}

}  // namespace justask::scene
