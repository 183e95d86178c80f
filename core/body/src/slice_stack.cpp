#include "scanstation/body/slice_stack.hpp"

#include "stack_repair.hpp"

#include <algorithm>
#include <cmath>

namespace scanstation::body {

std::vector<std::uint32_t> SliceStack::linkedAbove(std::size_t k, std::uint32_t contour) const {
  std::vector<std::uint32_t> found;
  if (k < links.size())
    for (const SliceLink& link : links[k])
      if (link.lower == contour) found.push_back(link.upper);
  return found;
}

std::vector<std::uint32_t> SliceStack::linkedBelow(std::size_t k, std::uint32_t contour) const {
  std::vector<std::uint32_t> found;
  if (k > 0)
    for (const SliceLink& link : links[k - 1])
      if (link.upper == contour) found.push_back(link.lower);
  return found;
}

bool contoursOverlap(const Contour& a, const Contour& b) {
  if (!bounds(a.points).overlaps(bounds(b.points))) return false;
  if (contains(b.points, areaCentroid(a.points)) || contains(a.points, areaCentroid(b.points))) return true;
  // Shapes that are off-centre of each other (a limb as it joins the torso): any shared area.
  const std::size_t step = std::max<std::size_t>(1, a.size() / 64);
  for (std::size_t i = 0; i < a.size(); i += step)
    if (contains(b.points, a.points[i])) return true;
  const std::size_t stepB = std::max<std::size_t>(1, b.size() / 64);
  for (std::size_t i = 0; i < b.size(); i += stepB)
    if (contains(a.points, b.points[i])) return true;
  return false;
}

namespace {

constexpr float shortBranchMm = 20;
constexpr float maxScrapAreaMm2 = 300;
constexpr float maxBridgedFraction = 0.5f;
constexpr float maxFragmentRatio = 0.1f;  // of the area of the loop it lies against
constexpr float fragmentGapMm = 6;
constexpr float maxVerticalGapMm = 200;  // a dark band of clothing is about 0.08 H
constexpr float maxMergeGapMm = 20;      // sections dropped where a limb joins the torso

// Short minor branches are dropped: tracks of at most `maxSlices` contours that end, or leave
// and rejoin a contour at least twice their size, at both ends -- a toe's tip, a scrap of noise,
// the lips inside the mouth's slit. They are too small for the body's model, and a contour that
// branches off and back within a slice or two would be bridged twice onto the same edges.
void removeShortBranches(SliceStack& stack, std::size_t maxSlices) {
  auto area = [&](std::size_t k, std::uint32_t c) { return signedArea(stack.slices[k].contours[c].points); };
  std::vector<std::vector<std::uint8_t>> drop(stack.slices.size());
  for (std::size_t k = 0; k < stack.slices.size(); ++k) drop[k].assign(stack.slices[k].contours.size(), 0);
  for (std::size_t k = 0; k < stack.slices.size(); ++k) {
    for (std::uint32_t c = 0; c < stack.slices[k].contours.size(); ++c) {
      // Tracks are walked from their lowest contour: one whose link below is not one to one.
      const auto below = stack.linkedBelow(k, c);
      if (below.size() > 1) continue;  // a merge: the bigger side of a branch
      if (below.size() == 1 && stack.linkedAbove(k - 1, below[0]).size() == 1) continue;  // inside a track
      float largest = area(k, c);
      std::vector<std::pair<std::size_t, std::uint32_t>> track{{k, c}};
      bool minorEnd = false;
      while (track.size() <= maxSlices) {
        const auto [tk, tc] = track.back();
        const auto above = stack.linkedAbove(tk, tc);
        if (above.empty()) {
          minorEnd = true;
          break;
        }
        if (above.size() > 1) break;  // it splits: not a minor branch
        const auto back = stack.linkedBelow(tk + 1, above[0]);
        if (back.size() > 1) {
          minorEnd = area(tk + 1, above[0]) >= 2 * largest;
          break;
        }
        track.emplace_back(tk + 1, above[0]);
        largest = std::max(largest, area(tk + 1, above[0]));
      }
      const bool minorStart = below.empty() || area(k - 1, below[0]) >= 2 * largest;
      // A short piece on its own (both ends open) may be a limb seen in pieces: only scraps go.
      const bool isolated = below.empty() && stack.linkedAbove(track.back().first, track.back().second).empty();
      if (isolated && largest > maxScrapAreaMm2) continue;
      if (track.size() <= maxSlices && minorStart && minorEnd)
        for (const auto& [tk, tc] : track) drop[tk][tc] = 1;
    }
  }
  eraseContours(stack, drop);
}

// A scan's small loop lying against a much bigger one in the same section is a piece of that
// surface cut off where the data was thin (the back of a calf, a knuckle), not a limb of its own:
// woven on its own it would branch off and back into the bigger one's tube.
void dropFragments(std::vector<Contour>& contours) {
  std::vector<std::uint8_t> drop(contours.size(), 0);
  for (std::size_t a = 0; a < contours.size(); ++a) {
    const float area = signedArea(contours[a].points);
    for (std::size_t b = 0; b < contours.size() && !drop[a]; ++b) {
      if (b == a || area >= maxFragmentRatio * signedArea(contours[b].points)) continue;
      drop[a] = std::ranges::any_of(contours[a].points, [&](const Point2& q) { return distanceToPolygon(contours[b].points, q) < fragmentGapMm; });
    }
  }
  std::size_t i = 0;
  std::erase_if(contours, [&](const Contour&) { return drop[i++] != 0; });
}

}  // namespace

SliceStack sliceBody(const SurfaceSections& surface, float spacing, unsigned threads) {
  SliceStack stack;
  stack.spacing = spacing;
  const AxisAlignedBox box = surface.bounds();
  const float bottom = std::max(surface.floorHeight(), box.min.y()) + 0.5f * spacing;
  std::vector<float> heights;
  for (float y = bottom; y < box.max.y(); y += spacing) heights.push_back(y);
  std::vector<std::vector<Contour>> sections = surface.horizontalSections(heights, threads);
  // A scan's section that is mostly bridge is a guess, not a measurement (the edge of a dark
  // band, partly decoded hair): the gap it sits in is filled from the sections either side.
  for (auto& contours : sections)
    std::erase_if(contours, [](const Contour& c) { return c.bridgedFraction() > maxBridgedFraction; });
  if (surface.measured())
    for (auto& contours : sections) dropFragments(contours);
  for (std::size_t k = 0; k < heights.size(); ++k) stack.slices.push_back({heights[k], std::move(sections[k])});
  stack.links.resize(stack.slices.empty() ? 0 : stack.slices.size() - 1);
  for (std::size_t k = 0; k + 1 < stack.slices.size(); ++k) relinkSlices(stack, k);
  removeShortBranches(stack, std::size_t(std::ceil(shortBranchMm / spacing)));
  // A scan: fill what the heads could not see.
  if (surface.measured()) {
    fillVerticalGaps(stack, std::size_t(std::ceil(maxVerticalGapMm / spacing)));
    joinEndsBelowMerges(stack, std::size_t(std::ceil(maxMergeGapMm / spacing)));
    stack.openTop = extendOpenTops(stack);
  }
  return stack;
}

}  // namespace scanstation::body
