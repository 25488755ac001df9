// Furniture of the procedural houses: bedrooms, offices and closets.

#include "furnisher.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

void Furnisher::bedroom() {
  const bool dbl = minSide() >= 2.9f && chance24(rng_, 0.8f);
  float bw = dbl ? uniform24(rng_, 1.4f, 1.8f) : uniform24(rng_, 0.9f, 1.05f);
  const float bl = uniform24(rng_, 1.95f, 2.1f);
  bool placedBed = false;
  for (int attempt = 0; attempt < 3 && !placedBed; ++attempt) {
    for (bool stands : {true, false}) {
      WallSpec s;
      s.hx = bw * 0.5f + (stands ? 0.52f : 0.03f);
      s.hy = bl * 0.5f + 0.04f;
      s.z1 = 1.2f;
      s.mount = Mount::Low;
      s.pref = WallSpec::Center;
      s.longestFirst = false;
      auto slot = planner_.findWall(s, rng_);
      if (!slot) continue;
      // Asymmetric group (one nightstand): keep the bed centred in its slot anyway.
      planner_.occupy(slot->foot, 0, 1.2f, Mount::Low);
      bed(*slot, bw, bl, stands);
      pictureAbove(*slot, 1.3f, bw);
      placedBed = true;
      break;
    }
    bw = std::max(0.9f, bw - 0.4f);
  }
  // Wardrobe.
  if (chance24(rng_, 0.8f)) {
    const float w = uniform24(rng_, 0.9f, 1.6f), h = std::min(uniform24(rng_, 1.9f, 2.2f), H() - 0.1f);
    if (auto s = placeSimple(w * 0.5f, 0.31f, h, Mount::Tall, WallSpec::Corner)) {
      cabinet(s->frame, w * 0.5f, 0.31f, h, w > 1.2f ? 3 : 2, wood_);
    }
  }
  // Dresser with a mirror or a plant on it.
  if (chance24(rng_, 0.65f)) {
    const float w = uniform24(rng_, 0.8f, 1.2f), h = uniform24(rng_, 0.75f, 0.9f);
    if (auto s = placeSimple(w * 0.5f, 0.24f, h, Mount::Low)) {
      chest(s->frame, w * 0.5f, 0.24f, h, 3, 2, wood_);
      if (chance24(rng_, 0.5f)) mirrorAbove(*s, h + 0.2f, std::min(w, 0.8f), 0.7f);
      else pictureAbove(*s, h + 0.35f, w);
      if (chance24(rng_, 0.5f)) plant(s->frame.shifted(w * 0.5f - 0.15f, 0), h, 0.35f, 0.14f);
      else vase(s->frame, -w * 0.3f, 0, h);
    }
  }
  if (area() > 11.0f && chance24(rng_, 0.5f)) deskCorner();
  if (chance24(rng_, 0.4f)) {
    const float w = uniform24(rng_, 0.6f, 1.0f), h = std::min(uniform24(rng_, 1.2f, 1.8f), H() - 0.1f);
    if (auto s = placeSimple(w * 0.5f, 0.16f, h, Mount::Tall)) bookcase(s->frame, w * 0.5f, 0.16f, h, wood_);
  }
  if (chance24(rng_, 0.4f)) {
    if (auto s = placeSimple(0.4f, 0.4f, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.05f)) armchair(s->frame, 0.4f, 0.4f, fabric_);
  }
  if (chance24(rng_, 0.5f)) floorPlant();
  if (chance24(rng_, 0.4f)) {
    if (auto s = placeSimple(0.2f, 0.2f, 0.5f, Mount::Low, WallSpec::Corner)) basket(s->frame, 0, 0, 0, 0.18f, 0.45f);
  }
  picture();
  if (chance24(rng_, 0.5f)) picture();
  ceilingLamps(1);
  if (chance24(rng_, 0.8f)) curtains();
}

void Furnisher::deskCorner() {
  const float w = uniform24(rng_, 1.0f, 1.5f), d = uniform24(rng_, 0.55f, 0.7f);
  WallSpec s;
  s.hx = w * 0.5f;
  s.hy = (d + 0.55f) * 0.5f;  // desk and the chair in front of it
  s.z1 = 1.3f;
  s.mount = Mount::Low;
  auto slot = place(s);
  if (!slot) return;
  const Frame desk = slot->frame.shifted(0, -s.hy + d * 0.5f);
  table(desk, w * 0.5f, d * 0.5f, 0.75f, wood_, false);
  monitor(desk, 0.75f, uniform24(rng_, 0.45f, 0.6f));
  keyboard(desk, 0.12f, 0.75f);
  if (chance24(rng_, 0.6f)) deskLamp(desk, w * 0.5f - 0.2f, -d * 0.5f + 0.1f, 0.75f);
  if (w > 1.2f && chance24(rng_, 0.5f)) bookStack(desk, -w * 0.5f + 0.2f, -d * 0.5f + 0.14f, 0.75f);
  Frame chairF = slot->frame.shifted(0, s.hy - 0.32f);
  chairF = Frame::quarter(chairF.x, chairF.y, chairF.z, int(std::lround(slot->frame.yaw / (kPi * 0.5f))) + 2);
  officeChair(chairF);
}

void Furnisher::office() {
  deskCorner();
  for (int k = 0, n = uniformInt(rng_, 1, 2); k < n; ++k) {
    const float w = uniform24(rng_, 0.8f, 1.2f), h = std::min(uniform24(rng_, 1.8f, 2.1f), H() - 0.1f);
    if (auto s = placeSimple(w * 0.5f, 0.18f, h, Mount::Tall)) bookcase(s->frame, w * 0.5f, 0.18f, h, wood_);
  }
  if (chance24(rng_, 0.7f)) {
    if (auto s = placeSimple(0.22f, 0.3f, 0.75f, Mount::Low, WallSpec::Corner)) chest(s->frame, 0.22f, 0.3f, 0.72f, 3, 1, st_.metal, "cabinet");
  }
  if (chance24(rng_, 0.4f)) {
    if (auto s = placeSimple(0.42f, 0.42f, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.05f)) armchair(s->frame, 0.42f, 0.42f, fabric());
  }
  floorPlant();
  picture();
  if (chance24(rng_, 0.5f)) wallClock();
  ceilingLamps(1);
  if (chance24(rng_, 0.6f)) curtains();
}

void Furnisher::closet() {
  const float h = std::min(2.1f, H() - 0.05f);
  for (int k = 0; k < 2; ++k) {
    float w = std::min(uniform24(rng_, 0.9f, 1.8f), maxSide() - 0.1f);
    for (; w >= 0.6f; w -= 0.3f) {
      if (auto s = placeSimple(w * 0.5f, 0.28f, h, Mount::Tall, WallSpec::Corner, 0, 0.01f)) {
        closetUnit(*s, w * 0.5f, 0.28f, h);
        break;
      }
    }
  }
  if (chance24(rng_, 0.6f)) {
    if (auto s = placeSimple(0.4f, 0.22f, 0.9f, Mount::Low)) chest(s->frame, 0.4f, 0.22f, 0.85f, 3, 1, wood_);
  }
  if (chance24(rng_, 0.5f)) {
    if (auto s = placeSimple(0.2f, 0.2f, 0.5f, Mount::Low, WallSpec::Corner)) basket(s->frame, 0, 0, 0, 0.18f, 0.45f);
  }
  ceilingLamps(1);
}

}  // namespace justask::scene::furniture
