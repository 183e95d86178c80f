#pragma once
// The body as the front view shows it: at every height, the x-span of each segment a sketch can
// be drawn around (the trunk, with the legs below the crotch; each arm below its armpit, where it
// hangs apart from the trunk), from the surface's vertices binned by height; and each segment's
// axis, the line its spans' centres follow (upright for the trunk, slanting for arms held out).
// Cheap enough to take for every sketch.

#include <array>
#include <limits>
#include <vector>

#include "scanstation/garment/dress_form.hpp"
#include "scanstation/garment/sketch_outline.hpp"

namespace scanstation::garment {

struct Span {
  float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
  bool present() const { return lo <= hi; }
  float centre() const { return 0.5f * (lo + hi); }
  // How far x is outside the span (0 inside).
  float distance(float x) const { return std::max({lo - x, x - hi, 0.0f}); }
  bool contains(float x) const { return x >= lo && x <= hi; }
};

class FrontProfile {
 public:
  static FrontProfile of(const DressForm& form);
  // The segment's span at height y, or nullptr where the segment is not.
  const Span* at(SketchSegment segment, float y) const;
  // Where the segment's axis is at height y, and its direction (unit, pointing down).
  float axisX(SketchSegment segment, float y) const;
  body::Point2 axisDirection(SketchSegment segment) const;

 private:
  static constexpr float binMm = 10;
  float floor_ = 0;
  std::vector<std::array<Span, 3>> bins_;
  struct Axis {
    float x = 0, y = 0, dxPerDy = 0;  // a point on it and its slope
  };
  std::array<Axis, 3> axes_{};
};

}  // namespace scanstation::garment
