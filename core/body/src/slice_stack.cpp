#include "scanstation/body/slice_stack.hpp"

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

SliceStack sliceBody(const SurfaceSections& surface, float spacing, unsigned threads) {
  SliceStack stack;
  stack.spacing = spacing;
  const AxisAlignedBox box = surface.bounds();
  const float bottom = std::max(surface.floorHeight(), box.min.y()) + 0.5f * spacing;
  std::vector<float> heights;
  for (float y = bottom; y < box.max.y(); y += spacing) heights.push_back(y);
  std::vector<std::vector<Contour>> sections = surface.horizontalSections(heights, threads);
  for (std::size_t k = 0; k < heights.size(); ++k) stack.slices.push_back({heights[k], std::move(sections[k])});
  stack.links.resize(stack.slices.empty() ? 0 : stack.slices.size() - 1);
  for (std::size_t k = 0; k + 1 < stack.slices.size(); ++k) {
    const auto& lower = stack.slices[k].contours;
    const auto& upper = stack.slices[k + 1].contours;
    for (std::uint32_t a = 0; a < lower.size(); ++a)
      for (std::uint32_t b = 0; b < upper.size(); ++b)
        if (contoursOverlap(lower[a], upper[b])) stack.links[k].push_back({a, b});
  }
  return stack;
}

}  // namespace scanstation::body
