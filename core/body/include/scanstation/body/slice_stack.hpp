#pragma once
// The body as a stack of horizontal sections, and how the contours of neighbouring sections
// connect: the topology that segmentation reads (two legs merging at the crotch, arms joining the
// torso at the armpits) and that the surface is woven along.

#include <cstdint>
#include <limits>
#include <vector>

#include "scanstation/body/section.hpp"
#include "scanstation/body/surface_sections.hpp"

namespace scanstation::body {

struct Slice {
  float y = 0;
  std::vector<Contour> contours;
};

struct SliceLink {
  std::uint32_t lower = 0;  // contour index in slice k
  std::uint32_t upper = 0;  // contour index in slice k + 1
};

struct SliceStack {
  float spacing = 0;
  std::vector<Slice> slices;
  std::vector<std::vector<SliceLink>> links;  // links[k]: between slices k and k + 1
  // The top of a dome added where a scan's sections stopped wide open (dark hair); -inf if none.
  float openTop = -std::numeric_limits<float>::infinity();

  std::vector<std::uint32_t> linkedAbove(std::size_t k, std::uint32_t contour) const;
  std::vector<std::uint32_t> linkedBelow(std::size_t k, std::uint32_t contour) const;
};

// Sections every `spacing` mm from just above the floor to the top of the surface, linked where
// a contour overlaps one in the next section. For a scan, heights where no data was (a dark
// band, a slice lost on a hand) are filled by blending the sections either side, and a top left
// wide open (dark hair) is closed by a fitted dome; the filled points are flagged as bridged.
SliceStack sliceBody(const SurfaceSections& surface, float spacing, unsigned threads = 0);

// Whether two contours of neighbouring sections belong to the same piece of surface.
bool contoursOverlap(const Contour& a, const Contour& b);

}  // namespace scanstation::body
