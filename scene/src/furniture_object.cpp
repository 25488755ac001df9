#include "furniture_object.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "justask/scene/mpcat40.h"

namespace justask::scene::furniture {

ObjectBuilder::ObjectBuilder(MeshBuilder& mb, std::vector<SceneObject>& objects, int room, const char* category, const Frame& f)
    : mb_(mb), objects_(objects), f_(f), name_(category) {
  const int cat = mpcat40Index(category);
  if (cat < 0) throw std::logic_error(std::string("furnishRoom: unknown mpcat40 category ") + category);
  ids_ = {cat, int(objects.size()), room};
  v0_ = mb.scene().positions.size();
}

void ObjectBuilder::box(float lx, float ly, float lz, float hx, float hy, float h, int mat, float uv, float yaw) {
  const Vec3f c = f_.at(lx, ly, lz);
  mb_.addBox(c.x(), c.y(), c.z(), hx, hy, h, f_.yaw + yaw, mat, ids_, uv);
}

void ObjectBuilder::cyl(float lx, float ly, float lz, float r, float h, int seg, int mat, float uv) {
  seg = std::max(seg, kMinRound);
  const Vec3f c = f_.at(lx, ly, lz);
  mb_.addCylinder(c.x(), c.y(), c.z(), r, h, seg, mat, ids_, uv);
}

void ObjectBuilder::tube(const Vec3f& a, const Vec3f& b, float r, int seg, int mat, float uv) {
  seg = std::max(seg, kMinRound);
  const Vec3f A = f_.at(a), B = f_.at(b);
  const Vec3f d = normalize(B - A);
  const Vec3f ref = std::abs(d.z()) < 0.9f ? Vec3f{0, 0, 1} : Vec3f{1, 0, 0};
  const Vec3f u = normalize(d.cross(ref)), w = d.cross(u);
  std::vector<Vec3f> ra, rb;
  for (int i = 0; i < seg; ++i) {
    const float t = 2.0f * kPi * float(i) / float(seg);
    const Vec3f o = u * (r * std::cos(t)) + w * (r * std::sin(t));
    ra.push_back(A + o);
    rb.push_back(B + o);
  }
  for (int i = 0; i < seg; ++i) {
    const size_t j = size_t(i), k = size_t((i + 1) % seg);
    mb_.addQuad(ra[j], ra[k], rb[k], rb[j], mat, ids_, uv);
    mb_.addTriangle(B, rb[j], rb[k], mat, ids_, uv);
    mb_.addTriangle(A, ra[k], ra[j], mat, ids_, uv);
  }
}

void ObjectBuilder::frustum(float lx, float ly, float lz, float r0, float r1, float h, int seg, int mat, float uv) {
  seg = std::max(seg, kMinRound);
  const Vec3f cb = f_.at(lx, ly, lz), ct = f_.at(lx, ly, lz + h);
  auto ring = [&](const Vec3f& c, float r, int i) {
    const float t = 2.0f * kPi * float(i) / float(seg);
    return Vec3f{c.x() + r * std::cos(t), c.y() + r * std::sin(t), c.z()};
  };
  for (int i = 0; i < seg; ++i) {
    const Vec3f b0 = ring(cb, r0, i), b1 = ring(cb, r0, i + 1), t0 = ring(ct, r1, i), t1 = ring(ct, r1, i + 1);
    if (r1 < 1e-4f) {
      mb_.addTriangle(b0, b1, ct, mat, ids_, uv);
    } else {
      mb_.addQuad(b0, b1, t1, t0, mat, ids_, uv);
      mb_.addTriangle(ct, t0, t1, mat, ids_, uv);
    }
    if (r0 > 1e-4f) mb_.addTriangle(cb, b1, b0, mat, ids_, uv);
  }
}

void ObjectBuilder::ellipsoid(float lx, float ly, float lz, float rx, float ry, float rz, int seg, int rings, int mat,
                              float uv, float phi0, float phi1) {
  seg = std::max(seg, kMinRound + 4);
  rings = std::max(rings, int(std::ceil(float(kMinRound) * (phi1 - phi0) / (2.0f * kPi))));
  auto p = [&](int ring, int i) {
    const float phi = phi0 + (phi1 - phi0) * float(ring) / float(rings);
    const float t = 2.0f * kPi * float(i) / float(seg);
    const float cr = std::cos(phi);
    return f_.at(lx + rx * cr * std::cos(t), ly + ry * cr * std::sin(t), lz + rz * std::sin(phi));
  };
  const bool southPole = phi0 <= -kPi * 0.5f + 1e-4f, northPole = phi1 >= kPi * 0.5f - 1e-4f;
  for (int k = 0; k < rings; ++k) {
    for (int i = 0; i < seg; ++i) {
      if (k == 0 && southPole) {
        mb_.addTriangle(p(0, 0), p(1, i + 1), p(1, i), mat, ids_, uv);
      } else if (k == rings - 1 && northPole) {
        mb_.addTriangle(p(k, i), p(k, i + 1), p(rings, 0), mat, ids_, uv);
      } else {
        mb_.addQuad(p(k, i), p(k, i + 1), p(k + 1, i + 1), p(k + 1, i), mat, ids_, uv);
      }
    }
  }
}

void ObjectBuilder::quad(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2, const Vec3f& p3, int mat, bool uv01,
                         float uv) {
  const size_t base = mb_.scene().uvs.size();
  mb_.addQuad(f_.at(p0), f_.at(p1), f_.at(p2), f_.at(p3), mat, ids_, uv);
  if (uv01) {
    auto& uvs = mb_.scene().uvs;
    uvs[base] = {0, 0};
    uvs[base + 1] = {1, 0};
    uvs[base + 2] = {1, 1};
    uvs[base + 3] = {0, 1};
  }
}

void ObjectBuilder::leaf(const Vec3f& a, const Vec3f& b, const Vec3f& c, int mat) {
  mb_.addTriangle(f_.at(a), f_.at(b), f_.at(c), mat, ids_);
  mb_.addTriangle(f_.at(a), f_.at(c), f_.at(b), mat, ids_);
}

void ObjectBuilder::finish() {
  done_ = true;
  const auto& pos = mb_.scene().positions;
  if (pos.size() == v0_) return;
  if (objects_.size() != size_t(ids_.instance)) throw std::logic_error("furnishRoom: nested object builders");
  Vec3f lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (size_t i = v0_; i < pos.size(); ++i) {
    const float dx = pos[i].x() - f_.x, dy = pos[i].y() - f_.y;
    const Vec3f l{f_.c * dx + f_.s * dy, -f_.s * dx + f_.c * dy, pos[i].z() - f_.z};
    lo = {std::min(lo.x(), l.x()), std::min(lo.y(), l.y()), std::min(lo.z(), l.z())};
    hi = {std::max(hi.x(), l.x()), std::max(hi.y(), l.y()), std::max(hi.z(), l.z())};
  }
  SceneObject o;
  o.index = ids_.instance;
  o.room = ids_.room;
  o.category = ids_.category;
  o.categoryName = name_;
  o.center = f_.at((lo.x() + hi.x()) * 0.5f, (lo.y() + hi.y()) * 0.5f, (lo.z() + hi.z()) * 0.5f);
  o.axis0 = {f_.c, f_.s, 0};
  o.axis1 = {-f_.s, f_.c, 0};
  o.halfSize = {(hi.x() - lo.x()) * 0.5f, (hi.y() - lo.y()) * 0.5f, (hi.z() - lo.z()) * 0.5f};
  objects_.push_back(o);
}

}  // namespace justask::scene::furniture
