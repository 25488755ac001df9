#include "justask/navgraph/candidates.h"

#include <array>
#include <cassert>
#include <cmath>

#include "justask/core/error.h"
#include "justask/navgraph/navigable.h"

namespace justask::navgraph {

struct CandidateIndex::Entry {
  std::array<CandidateList, kHeadingCount> byHeading;
};

namespace {

// Candidates relative to heading 0; the other base headings differ only in `heading`.
CandidateList computeAbsolute(const NavGraph& graph, int vp, const CameraConfig& camera) {
  const double cosHalf = camera.cosHalfHfov();
  CandidateList out;
  std::vector<NavigableLocation> nav;
  for (int ix = 0; ix < kViewCount; ++ix) {
    const double h = viewHeading(ix), e = viewElevation(ix);
    computeNavigable(graph, vp, h, e, cosHalf, nav);
    for (size_t j = 1; j < nav.size(); ++j) {
      const NavigableLocation& loc = nav[j];
      const double d = std::sqrt(loc.relHeading * loc.relHeading + loc.relElevation * loc.relElevation);
      CandidateView* slot = nullptr;
      for (auto& c : out) {
        if (c.viewpoint == loc.viewpoint) slot = &c;
      }
      if (slot && !(d < slot->centreDistance)) continue;
      if (!slot) slot = &out.emplace_back();
      slot->viewpoint = loc.viewpoint;
      slot->viewIndex = ix;
      slot->navigableIndex = int(j);
      slot->absHeading = h + loc.relHeading;
      slot->elevation = e + loc.relElevation;
      slot->centreDistance = d;
      slot->distance = loc.relDistance;
    }
  }
  return out;
}

void setRelative(CandidateList& list, int headingIndex) {
  const double base = headingIndex * kHeadingIncrement;
  for (auto& c : list) c.heading = wrapToPi(c.absHeading - base);
}

void checkHeadingIndex(int headingIndex) {
  if (headingIndex < 0 || headingIndex >= kHeadingCount) {
    throw InvalidArgument("heading index must be in [0, 12), got " + std::to_string(headingIndex));
  }
}

}  // namespace

CandidateIndex::CandidateIndex(std::shared_ptr<const NavGraphSet> graphs, CameraConfig camera)
    : graphs_(std::move(graphs)), camera_(camera) {
  camera_.validate();
  for (int s = 0; s < graphs_->size(); ++s) {
    const size_t n = size_t(graphs_->at(s).size());
    auto slots = std::make_unique<std::atomic<const Entry*>[]>(n);
    for (size_t i = 0; i < n; ++i) slots[i].store(nullptr, std::memory_order_relaxed);
    slots_.push_back(std::move(slots));
  }
}

CandidateIndex::~CandidateIndex() = default;

int nearestHeadingIndex(double heading) {
  const double h = std::fmod(std::fmod(heading, 2 * kPi) + 2 * kPi, 2 * kPi);
  return int(std::lround(h / kHeadingIncrement)) % kHeadingCount;
}

CandidateList CandidateIndex::compute(const NavGraph& graph, int vp, int headingIndex,
                                      const CameraConfig& camera) {
  checkHeadingIndex(headingIndex);
  CandidateList list = computeAbsolute(graph, vp, camera);
  setRelative(list, headingIndex);
  return list;
}

const CandidateIndex::Entry& CandidateIndex::entry(int scan, int vp) const {
  std::atomic<const Entry*>& slot = slots_[size_t(scan)][size_t(vp)];
  if (const Entry* e = slot.load(std::memory_order_acquire)) return *e;
  std::lock_guard<std::mutex> lock(mutex_);
  if (const Entry* e = slot.load(std::memory_order_acquire)) return *e;
  auto fresh = std::make_unique<Entry>();
  const CandidateList abs = computeAbsolute(graphs_->at(scan), vp, camera_);
  for (int h = 0; h < kHeadingCount; ++h) {
    fresh->byHeading[size_t(h)] = abs;
    setRelative(fresh->byHeading[size_t(h)], h);
  }
  const Entry* raw = fresh.get();
  owned_.push_back(std::move(fresh));
  slot.store(raw, std::memory_order_release);
  return *raw;
}

const CandidateList& CandidateIndex::get(int scan, int vp, int headingIndex) const {
  assert(headingIndex >= 0 && headingIndex < kHeadingCount);
  return entry(scan, vp).byHeading[size_t(headingIndex)];
}

const CandidateList& CandidateIndex::get(const std::string& scan, const std::string& vp,
                                         int headingIndex) const {
  checkHeadingIndex(headingIndex);
  const int s = graphs_->index(scan);
  return get(s, graphs_->at(s).index(vp), headingIndex);
}

}  // namespace justask::navgraph
