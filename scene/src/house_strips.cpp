#include "house_strips.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

#include "house_common.h"
#include "random.h"

namespace justask::scene::house {

// ---------------------------------------------------------------------------------------------
// Modules of a strip.

Slice sliceFor(char code, std::mt19937_64& rng) {
  Slice s;
  s.front = code;
  auto set = [&](float lo, float a, float b, float hi) {
    s.lo = lo;
    s.nom = uniform53(rng, a, b);
    s.hi = hi;
  };
  switch (code) {
    case 'b': set(3.0f, 3.2f, 4.0f, 4.9f); break;
    case 'o': set(2.6f, 2.8f, 3.4f, 4.3f); break;
    case 'f': set(3.8f, 4.2f, 5.0f, 6.4f); break;
    case 'l': set(5.0f, 5.2f, 6.2f, 8.0f); break;
    case 'k': set(2.8f, 3.0f, 3.8f, 4.9f); break;
    case 'd': set(3.0f, 3.2f, 3.8f, 4.9f); break;
    case 'e': set(1.8f, 2.0f, 2.4f, 3.1f); break;
    case 'a': set(2.0f, 2.2f, 2.6f, 3.4f); break;
    case 'j': set(1.8f, 1.9f, 2.3f, 3.1f); break;
    case 't': set(1.45f, 1.5f, 1.7f, 2.2f); break;
    case 'c': set(1.45f, 1.5f, 1.75f, 2.2f); break;
    default: set(3.0f, 3.0f, 3.5f, 4.5f); break;
  }
  return s;
}

namespace {

/// Depth range of a small room as the back cell of a column, metres.
std::pair<float, float> backDepth(char code) {
  switch (code) {
    case 'a': return {2.0f, 2.5f};
    case 'j': return {1.8f, 2.3f};
    default: return {1.45f, 1.8f};  // c, t
  }
}

Slice columnFor(char front, char back, std::mt19937_64& rng) {
  const Slice f = sliceFor(front, rng), b = sliceFor(back, rng);
  Slice s;
  s.front = front;
  s.back = back;
  s.lo = std::max(f.lo, b.lo);
  s.nom = std::max(f.nom, b.nom);
  s.hi = std::min(2.8f, std::max(f.hi, b.hi));
  const auto d = backDepth(back);
  s.backLo = d.first;
  s.backHi = d.second;
  return s;
}

float moduleSum(const Module& m, float Slice::*field) {
  float s = 0;
  for (const auto& x : m) s += x.*field;
  return s;
}

}  // namespace

StripSums sums(const std::vector<Module>& strip) {
  StripSums s;
  for (const auto& m : strip) {
    s.lo += moduleSum(m, &Slice::lo);
    s.nom += moduleSum(m, &Slice::nom);
    s.hi += moduleSum(m, &Slice::hi);
  }
  return s;
}

void stretch(std::vector<Module>& strip, float length) {
  const StripSums s = sums(strip);
  const float delta = length - s.nom;
  const float room = delta >= 0 ? s.hi - s.nom : s.nom - s.lo;
  const bool within = room >= std::abs(delta) - kEps && room > kEps;
  for (auto& m : strip) {
    for (auto& x : m) {
      if (within) {
        const float r = delta >= 0 ? x.hi - x.nom : x.nom - x.lo;
        x.width = x.nom + delta * r / room;
      } else {
        x.width = x.nom * length / s.nom;
      }
    }
  }
}

std::vector<Module> makeModules(const std::vector<char>& codes, std::mt19937_64& rng, double twinShare) {
  std::vector<Module> mods;
  std::vector<char> small;
  const bool hasD = std::count(codes.begin(), codes.end(), 'd') > 0;
  const bool hasE = std::count(codes.begin(), codes.end(), 'e') > 0;
  for (char c : codes) {
    if (!isThrough(c)) {
      small.push_back(c);
      continue;
    }
    if ((c == 'd' && hasD) || (c == 'e' && hasE)) continue;  // placed with k / l
    if (c == 'k' && hasD) {
      Module m{sliceFor('k', rng), sliceFor('d', rng)};
      if (chance53(rng, 0.5)) std::swap(m[0], m[1]);
      mods.push_back(m);
    } else if (c == 'l' && hasE) {
      Module m{sliceFor('e', rng), sliceFor('l', rng)};
      if (chance53(rng, 0.5)) std::swap(m[0], m[1]);
      mods.push_back(m);
    } else {
      mods.push_back(Module{sliceFor(c, rng)});
    }
  }
  std::vector<bool> hasColumn(mods.size(), false);
  // First slice (module, slice) whose room is one of `prefs` (in preference order).
  auto findHost = [&](const char* prefs) -> std::pair<int, int> {
    for (const char* p = prefs; *p; ++p) {
      for (size_t m = 0; m < mods.size(); ++m) {
        if (hasColumn[m]) continue;
        for (size_t s = 0; s < mods[m].size(); ++s) {
          if (mods[m][s].front == *p && mods[m][s].back == 0) return {int(m), int(s)};
        }
      }
    }
    return {-1, -1};
  };
  auto take = [&](const char* prefs) -> char {
    for (const char* p = prefs; *p; ++p) {
      auto it = std::find(small.begin(), small.end(), *p);
      if (it != small.end()) {
        small.erase(it);
        return *p;
      }
    }
    return 0;
  };
  // A column goes next to its host slice, at an end of the module (never between kitchen and
  // dining or entry and living).
  auto attach = [&](Slice col, std::pair<int, int> host) {
    Module& m = mods[size_t(host.first)];
    const bool first = host.second == 0, last = host.second + 1 == int(m.size());
    const bool after = last && (!first || chance53(rng, 0.5));
    col.hostSide = after ? -1 : +1;
    m.insert(m.begin() + host.second + (after ? 1 : 0), col);
    hasColumn[size_t(host.first)] = true;
  };
  // Closets: off a bedroom, with an ensuite bathroom behind them or a small room in front.
  while (take("c")) {
    auto host = findHost("bofl");
    Slice col;
    if (char p = take("a")) {
      col = columnFor('c', p, rng);
    } else if (char q = take("jtc")) {
      col = columnFor(q, 'c', rng);
    } else {
      col = sliceFor('c', rng);
    }
    if (host.first >= 0) {
      attach(col, host);
    } else {
      mods.push_back(Module{col});
      hasColumn.push_back(true);
    }
  }
  // Toilets: a powder room in front of a storage closet or laundry, off a living area or
  // office; alone (it would span the strip's depth) it becomes a bathroom.
  while (take("t")) {
    auto host = findHost("olfekdb");
    const char back = host.first >= 0 ? take("cj") : 0;
    if (back) {
      attach(columnFor('t', back, rng), host);
    } else {
      small.push_back('a');
    }
  }
  for (char c : small) mods.push_back(Module{sliceFor(c, rng)});
  // Twin bedrooms side by side (the paper's ambiguity).
  std::vector<size_t> plain;
  for (size_t m = 0; m < mods.size(); ++m) {
    if (mods[m].size() == 1 && mods[m][0].front == 'b' && mods[m][0].back == 0) plain.push_back(m);
  }
  if (plain.size() >= 2 && chance53(rng, twinShare)) {
    Slice a = mods[plain[0]][0];
    a.nom = 0.5f * (a.nom + mods[plain[1]][0].nom);
    a.twin = true;
    mods[plain[0]] = Module{a, a};
    mods.erase(mods.begin() + long(plain[1]));
  }
  return mods;
}

std::vector<Split> splits(const std::vector<Module>& mods, bool relaxed) {
  std::vector<Split> out;
  const size_t n = mods.size();
  if (n < 2 || n > 16) return out;
  for (uint32_t mask = 1; mask + 1 < (1u << n); ++mask) {
    StripSums a, b;
    for (size_t m = 0; m < n; ++m) {
      StripSums& x = (mask >> m) & 1u ? b : a;
      x.lo += moduleSum(mods[m], &Slice::lo);
      x.nom += moduleSum(mods[m], &Slice::nom);
      x.hi += moduleSum(mods[m], &Slice::hi);
    }
    Split s;
    s.mask = mask;
    s.lo = relaxed ? 0.8f * std::max(a.lo, b.lo) : std::max(a.lo, b.lo);
    s.hi = relaxed ? 1e30f : std::min(a.hi, b.hi);
    s.nom = std::max(a.nom, b.nom);
    s.imbalance = std::abs(a.nom - b.nom);
    if (s.lo <= s.hi + kEps) out.push_back(s);
  }
  std::stable_sort(out.begin(), out.end(), [](const Split& x, const Split& y) { return x.imbalance < y.imbalance; });
  return out;
}

void split(const std::vector<Module>& mods, uint32_t mask, std::vector<Module>& south, std::vector<Module>& north) {
  for (size_t m = 0; m < mods.size(); ++m) ((mask >> m) & 1u ? north : south).push_back(mods[m]);
}

bool contains(const std::vector<Module>& strip, char code) {
  for (const auto& m : strip) {
    for (const auto& s : m) {
      if (s.front == code || s.back == code) return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Room lists.

std::vector<char> privateRooms(int count, std::mt19937_64& rng, bool upper) {
  std::vector<char> v;
  auto n = [&](char c) { return int(std::count(v.begin(), v.end(), c)); };
  if (count >= 1) v.push_back('b');
  if (count >= 2) v.push_back('a');
  if (upper && count >= 3) v.push_back('b');
  while (int(v.size()) < count) {
    const int nb = n('b');
    const double w[] = {
        nb < 4 ? 3.0 : 0.0,                                  // b
        n('c') < nb ? 2.2 : 0.0,                             // c
        n('o') < (count >= 8 ? 2 : 1) ? 1.4 : 0.0,           // o
        n('j') < 1 ? 1.3 : 0.0,                              // j
        n('a') < 1 + nb / 2 ? 1.3 : 0.0,                     // a
        (!upper && n('t') < 1 && n('a') >= 1) ? 0.6 : 0.0,   // t
        (n('f') < 1 && count >= 6) ? 0.5 : 0.0,              // f
    };
    const char codes[] = {'b', 'c', 'o', 'j', 'a', 't', 'f'};
    double total = 0;
    for (double x : w) total += x;
    if (total <= 0) {
      v.push_back('o');
      continue;
    }
    double r = unit53(rng) * total;
    size_t k = 0;
    while (k + 1 < std::size(w) && r >= w[k]) r -= w[k++];
    v.push_back(codes[k]);
  }
  return v;
}

std::vector<char> groundRooms(int count, std::mt19937_64& rng) {
  std::vector<char> v{'l', 'k', 'd'};
  const char pool[] = {'e', 'o', 'f', 't', 'j', 'a', 'b', 'c'};
  const double weight[] = {1.2, 1.0, 0.8, 1.0, 1.0, 0.6, 0.5, 0.7};
  std::vector<bool> used(std::size(pool), false);
  while (int(v.size()) < count) {
    double total = 0;
    for (size_t k = 0; k < std::size(pool); ++k) total += used[k] ? 0.0 : weight[k];
    if (total <= 0) {
      v.push_back('o');
      continue;
    }
    double r = unit53(rng) * total;
    size_t pick = 0;
    for (size_t k = 0; k < std::size(pool); ++k) {
      if (used[k]) continue;
      pick = k;
      if (r < weight[k]) break;
      r -= weight[k];
    }
    used[pick] = true;
    v.push_back(pool[pick]);
  }
  return v;
}

}  // namespace justask::scene::house
