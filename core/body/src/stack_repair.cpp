#include "stack_repair.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "zero_contours.hpp"

namespace scanstation::body {
namespace {

constexpr float maxSlantMm = 25;
constexpr double domeHeightRatio = 1.05;
constexpr float wideSectionAreaMm2 = 3.14159265f * 30 * 30;  // a torso's, a thigh's, a head's
constexpr float minScrapBridged = 0.35f;  // a lone piece with more of it guessed is a scrap
constexpr std::size_t closingTrendSlices = 5;  // the top sections a closing crown is fitted to

bool overlapsAny(const Contour& c, const std::vector<const Contour*>& set) {
  return std::ranges::any_of(set, [&](const Contour* other) { return contoursOverlap(c, *other); });
}

// Signed distance to a set of contours on `grid`'s nodes (negative inside any).
std::vector<float> signedDistance(const ScalarGrid& grid, const std::vector<const Contour*>& set) {
  std::vector<float> field(grid.value.size());
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      const Point2 q = grid.node(i, j);
      float distance = std::numeric_limits<float>::infinity();
      bool inside = false;
      for (const Contour* c : set) {
        distance = std::min(distance, distanceToPolygon(c->points, q));
        inside = inside || contains(c->points, q);
      }
      field[grid.index(i, j)] = inside ? -distance : distance;
    }
  return field;
}

Point2 setCentroid(const std::vector<const Contour*>& set) {
  Point2 sum(0, 0);
  float area = 0;
  for (const Contour* c : set) {
    const float a = std::max(signedArea(c->points), 1e-3f);
    sum += a * areaCentroid(c->points);
    area += a;
  }
  return sum / area;
}

std::vector<const Contour*> shifted(const std::vector<const Contour*>& set, const Point2& by, std::vector<Contour>& storage) {
  storage.clear();
  for (const Contour* c : set) {
    Contour moved = *c;
    for (Point2& p : moved.points) p -= by;
    storage.push_back(std::move(moved));
  }
  std::vector<const Contour*> out;
  for (const Contour& c : storage) out.push_back(&c);
  return out;
}

// The sections between `below` and `above`, `steps` slices apart: their signed distance fields,
// each about its own centroid (a limb slants), blended linearly, the centroid moving with them.
std::vector<std::vector<Contour>> blend(const std::vector<const Contour*>& belowSet, const std::vector<const Contour*>& aboveSet,
                                        std::size_t steps) {
  const Point2 from = setCentroid(belowSet), to = setCentroid(aboveSet);
  std::vector<Contour> belowStorage, aboveStorage;
  const std::vector<const Contour*> below = shifted(belowSet, from, belowStorage), above = shifted(aboveSet, to, aboveStorage);
  Box2 box = bounds(below[0]->points);
  for (const auto* set : {&below, &above})
    for (const Contour* c : *set) {
      const Box2 b = bounds(c->points);
      box.min = box.min.cwiseMin(b.min);
      box.max = box.max.cwiseMax(b.max);
    }
  const float cell = 2, margin = 10;
  ScalarGrid grid;
  grid.reset(int((box.max.x() - box.min.x() + 2 * margin) / cell) + 2, int((box.max.y() - box.min.y() + 2 * margin) / cell) + 2,
             cell, box.min - Point2(margin, margin));
  std::ranges::fill(grid.known, std::uint8_t(1));
  const std::vector<float> a = signedDistance(grid, below), b = signedDistance(grid, above);
  std::vector<std::vector<Contour>> out;
  for (std::size_t s = 1; s < steps; ++s) {
    const float t = float(s) / float(steps);
    for (std::size_t k = 0; k < grid.value.size(); ++k) grid.value[k] = (1 - t) * a[k] + t * b[k];
    std::vector<Contour> contours = traceZeroContours(grid, 1.0f, 0.0f);
    const Point2 centre = (1 - t) * from + t * to;
    for (Contour& c : contours) {
      for (Point2& p : c.points) p += centre;
      std::ranges::fill(c.bridged, std::uint8_t(1));
    }
    out.push_back(std::move(contours));
  }
  return out;
}

}  // namespace

void relinkSlices(SliceStack& stack, std::size_t k) {
  stack.links[k].clear();
  const auto& lower = stack.slices[k].contours;
  const auto& upper = stack.slices[k + 1].contours;
  for (std::uint32_t a = 0; a < lower.size(); ++a)
    for (std::uint32_t b = 0; b < upper.size(); ++b)
      if (contoursOverlap(lower[a], upper[b])) stack.links[k].push_back({a, b});
}

void eraseContours(SliceStack& stack, const std::vector<std::vector<std::uint8_t>>& drop) {
  for (std::size_t k = 0; k < stack.slices.size(); ++k) {
    auto& contours = stack.slices[k].contours;
    std::size_t kept = 0;
    for (std::size_t c = 0; c < contours.size(); ++c) {
      if (drop[k][c]) continue;
      if (kept != c) contours[kept] = std::move(contours[c]);
      ++kept;
    }
    contours.resize(kept);
  }
  for (std::size_t k = 0; k + 1 < stack.slices.size(); ++k) relinkSlices(stack, k);
}

// Marks everything linked above (or below) (k, c), transitively, if all of it is smaller than
// `limit` and lies within `maxSlices` of k; false (and nothing marked) otherwise.
bool markScraps(const SliceStack& stack, std::size_t k, std::uint32_t c, bool above, float limit, std::size_t maxSlices,
                std::vector<std::vector<std::uint8_t>>& drop) {
  std::vector<std::pair<std::size_t, std::uint32_t>> todo{{k, c}}, found;
  while (!todo.empty()) {
    const auto [tk, tc] = todo.back();
    todo.pop_back();
    const std::size_t next = above ? tk + 1 : tk - 1;
    for (std::uint32_t linked : above ? stack.linkedAbove(tk, tc) : stack.linkedBelow(tk, tc)) {
      if (signedArea(stack.slices[next].contours[linked].points) >= limit) return false;
      if ((above ? next - k : k - next) > maxSlices) return false;
      if (std::ranges::find(found, std::pair{next, linked}) != found.end()) continue;
      found.emplace_back(next, linked);
      todo.emplace_back(next, linked);
    }
  }
  for (const auto& [fk, fc] : found) drop[fk][fc] = 1;
  return true;
}

// The edges of a gap in the data leave scraps: a few small, half-guessed sections hanging under a
// wide one, or standing alone in the gap. They would split the gap into pieces that blend toward
// them; dropped, the gap is filled whole from the sections either side.
void dropGapScraps(SliceStack& stack, std::size_t maxGapSlices) {
  std::vector<std::vector<std::uint8_t>> drop(stack.slices.size());
  for (std::size_t k = 0; k < stack.slices.size(); ++k) drop[k].assign(stack.slices[k].contours.size(), 0);
  bool any = false;
  for (std::size_t k = 1; k < stack.slices.size(); ++k)
    for (std::uint32_t c = 0; c < stack.slices[k].contours.size(); ++c) {
      const float area = signedArea(stack.slices[k].contours[c].points);
      if (!drop[k][c] && area >= wideSectionAreaMm2 && !stack.linkedBelow(k, c).empty())
        any |= markScraps(stack, k, c, false, 0.1f * area, maxGapSlices, drop);
    }
  for (std::size_t k = 0; k < stack.slices.size(); ++k)
    for (std::uint32_t c = 0; c < stack.slices[k].contours.size(); ++c) {
      if (!stack.linkedBelow(k, c).empty()) continue;
      std::vector<std::pair<std::size_t, std::uint32_t>> track{{k, c}};
      float largest = 0, bridged = 0;
      for (;;) {
        const auto [tk, tc] = track.back();
        largest = std::max(largest, signedArea(stack.slices[tk].contours[tc].points));
        bridged += stack.slices[tk].contours[tc].bridgedFraction();
        const auto above = stack.linkedAbove(tk, tc);
        if (above.size() != 1 || stack.linkedBelow(tk + 1, above[0]).size() != 1) {
          if (!above.empty()) track.clear();  // it joins something: not alone
          break;
        }
        track.emplace_back(tk + 1, above[0]);
      }
      if (track.empty() || largest >= wideSectionAreaMm2 || bridged < minScrapBridged * float(track.size())) continue;
      for (const auto& [tk, tc] : track) drop[tk][tc] = 1;
      any = true;
    }
  if (any) eraseContours(stack, drop);
}

void fillVerticalGaps(SliceStack& stack, std::size_t maxGapSlices) {
  dropGapScraps(stack, maxGapSlices);
  for (std::size_t kb = 2; kb < stack.slices.size(); ++kb) {
    for (std::uint32_t c = 0; c < stack.slices[kb].contours.size(); ++c) {
      if (!stack.linkedBelow(kb, c).empty()) continue;
      const Contour& start = stack.slices[kb].contours[c];
      // The nearest slice below where something under this contour ends.
      // A limb slants, up to 45 degrees: what continues it g slices down may lie g spacings
      // aside -- but no more than a short gap's worth, or unrelated pieces would be joined.
      auto under = [&](const Contour& other, std::size_t g) {
        return bounds(other.points).overlaps(bounds(start.points), std::min(float(g) * stack.spacing, maxSlantMm));
      };
      std::size_t ka = kb;
      for (std::size_t g = 2; g <= maxGapSlices && g <= kb && ka == kb; ++g) {
        const std::size_t k = kb - g;
        for (std::uint32_t a = 0; a < stack.slices[k].contours.size(); ++a)
          if (stack.linkedAbove(k, a).empty() && under(stack.slices[k].contours[a], g)) ka = k;
      }
      if (ka == kb) continue;
      std::vector<const Contour*> above{&start}, below;
      for (std::uint32_t a = 0; a < stack.slices[ka].contours.size(); ++a)
        if (stack.linkedAbove(ka, a).empty() && under(stack.slices[ka].contours[a], kb - ka))
          below.push_back(&stack.slices[ka].contours[a]);
      if (below.empty()) continue;  // what lies under it goes on upward elsewhere: not a gap
      for (std::uint32_t b = 0; b < stack.slices[kb].contours.size(); ++b)
        if (b != c && stack.linkedBelow(kb, b).empty() && overlapsAny(stack.slices[kb].contours[b], below))
          above.push_back(&stack.slices[kb].contours[b]);
      std::vector<std::vector<Contour>> filled = blend(below, above, kb - ka);
      for (std::size_t s = 0; s < filled.size(); ++s)
        for (Contour& contour : filled[s]) stack.slices[ka + 1 + s].contours.push_back(std::move(contour));
      for (std::size_t k = ka; k < kb; ++k) relinkSlices(stack, k);
    }
  }
}

// How high the dome over an open top section (slice k, contour c, equivalent radius r) rises.
// The skull above its widest section is close to a half spheroid whose height is 1.05 times that
// section's equivalent radius (1.04 to 1.07 on the shipped heads): that is the dome over a top
// that stopped wide open (dark hair). A top that was already closing (the crown's last few mm,
// seen too obliquely) ends where its sections would shrink to nothing: their squared radius is
// quadratic in height on a spheroid, fitted to the sections below and followed up to zero.
double domeHeight(const SliceStack& stack, std::size_t k, std::uint32_t c, float radius) {
  const double openDome = domeHeightRatio * radius;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  std::uint32_t contour = c;
  std::size_t fitted = 0;
  double widest = 0;
  for (std::size_t slice = k;; --slice) {
    const double t = stack.slices[slice].y - stack.slices[k].y;
    const double r2 = std::max(0.0f, signedArea(stack.slices[slice].contours[contour].points)) / 3.14159265;
    const Eigen::Vector3d basis(1, t, t * t);
    normal += basis * basis.transpose();
    rhs += basis * r2;
    widest = std::max(widest, r2);
    if (++fitted == closingTrendSlices || slice == 0) break;
    const auto below = stack.linkedBelow(slice, contour);
    if (below.size() != 1) break;
    contour = below[0];
  }
  // Closing: the top has shrunk well below the sections under it (to under 0.84 of their radius).
  if (fitted < closingTrendSlices || double(radius) * radius > 0.7 * widest) return openDome;
  const Eigen::Vector3d q = normal.ldlt().solve(rhs);  // r^2 = q0 + q1 t + q2 t^2
  if (q[1] >= 0) return openDome;  // still widening or level at the top: open
  double apex = -q[0] / q[1];      // where a linear fall would end
  if (q[2] < 0) apex = (-q[1] - std::sqrt(q[1] * q[1] - 4 * q[0] * q[2])) / (2 * q[2]);
  return std::clamp(apex, 0.0, openDome);
}

void joinEndsBelowMerges(SliceStack& stack, std::size_t maxGapSlices) {
  bool any = false;
  for (std::size_t k = 0; k + 2 < stack.slices.size(); ++k)
    for (std::uint32_t c = 0; c < stack.slices[k].contours.size(); ++c) {
      if (!stack.linkedAbove(k, c).empty() || stack.linkedBelow(k, c).empty()) continue;
      const Contour end = stack.slices[k].contours[c];
      const Point2 centre = areaCentroid(end.points);
      std::size_t joinAt = 0;
      for (std::size_t g = 2; g <= maxGapSlices && k + g < stack.slices.size() && joinAt == 0; ++g)
        for (const Contour& above : stack.slices[k + g].contours)
          if (contains(above.points, centre)) joinAt = k + g;
      if (joinAt == 0) continue;
      Contour copy = end;
      std::ranges::fill(copy.bridged, std::uint8_t(1));
      for (std::size_t j = k + 1; j < joinAt; ++j) stack.slices[j].contours.push_back(copy);
      for (std::size_t j = k; j < joinAt; ++j) relinkSlices(stack, j);
      any = true;
    }
  (void)any;
}

float extendOpenTops(SliceStack& stack, float minOpenRadiusMm) {
  float highest = -std::numeric_limits<float>::infinity();
  // Scraps over wide tops first, so that those tops are open.
  std::vector<std::vector<std::uint8_t>> drop(stack.slices.size());
  for (std::size_t k = 0; k < stack.slices.size(); ++k) drop[k].assign(stack.slices[k].contours.size(), 0);
  bool any = false;
  for (std::size_t k = 0; k + 1 < stack.slices.size(); ++k)
    for (std::uint32_t c = 0; c < stack.slices[k].contours.size(); ++c) {
      const float area = signedArea(stack.slices[k].contours[c].points);
      if (!drop[k][c] && area >= 3.14159265f * minOpenRadiusMm * minOpenRadiusMm && !stack.linkedAbove(k, c).empty())
        any |= markScraps(stack, k, c, true, 0.1f * area, stack.slices.size(), drop);
    }
  if (any) eraseContours(stack, drop);
  for (std::size_t k = 0; k < stack.slices.size(); ++k) {
    for (std::uint32_t c = 0; c < stack.slices[k].contours.size(); ++c) {
      if (!stack.linkedAbove(k, c).empty()) continue;
      const Contour top = stack.slices[k].contours[c];
      const float radius = std::sqrt(std::max(0.0f, signedArea(top.points)) / 3.14159265f);
      if (radius < minOpenRadiusMm) continue;
      const double y0 = stack.slices[k].y;
      const Point2 centre = areaCentroid(top.points);
      const double height = domeHeight(stack, k, c, radius);
      const float topY = float(y0 + height);
      highest = std::max(highest, topY);
      std::uint32_t below = c;
      for (std::size_t up = k + 1;; ++up) {
        const float y = stack.slices[k].y + float(up - k) * stack.spacing;
        const double dy = (y - y0) / height;
        const double r = radius * std::sqrt(std::max(0.0, 1 - dy * dy));
        if (y >= topY || r < 3) break;
        if (up >= stack.slices.size()) {
          stack.slices.push_back({y, {}});
          stack.links.emplace_back();
        }
        Contour ring = top;
        const float scale = float(r) / radius;
        for (Point2& p : ring.points) p = centre + scale * (p - centre);
        std::ranges::fill(ring.bridged, std::uint8_t(1));
        stack.slices[up].contours.push_back(std::move(ring));
        stack.links[up - 1].push_back({below, std::uint32_t(stack.slices[up].contours.size() - 1)});
        below = std::uint32_t(stack.slices[up].contours.size() - 1);
      }
    }
  }
  return highest;
}

}  // namespace scanstation::body
