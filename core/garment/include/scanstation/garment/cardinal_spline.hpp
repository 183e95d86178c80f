#pragma once
// Cardinal splines (thesis eq. 6-1, 6-2), the smooth curves a garment's sketched outline becomes.
// Segment i runs from control P_i to P_{i+1}, leaving and arriving with the tangents
// s (P_{i+1} - P_{i-1}) and s (P_{i+2} - P_i), where s = (1 - tension) / 2. Past the two ends,
// phantom controls reflected through the end ones (P_{-1} = 2 P_0 - P_1, P_n = 2 P_{n-1} - P_{n-2})
// stand in. A segment depends on four controls only, so moving P_k changes segments k-2..k+1 alone.

#include <cstddef>
#include <vector>

#include "scanstation/body/section.hpp"
#include "scanstation/common/error.hpp"

namespace scanstation::garment {

struct CardinalSpline {
  std::vector<body::Point2> controls;  // the curve passes through each, in order
  float tension = 0.5f;

  std::size_t segmentCount() const { return controls.size() < 2 ? 0 : controls.size() - 1; }
  // The point at parameter t in [0, 1] of a segment < segmentCount().
  body::Point2 point(std::size_t segment, float t) const;
  // The curve as a polyline: every control point, and between them points at most stepMm apart
  // (a step that is not positive gives the control points alone).
  std::vector<body::Point2> sample(float stepMm) const;
};

// The spline with evenly spaced controls, about spacingMm apart, that best fits a polyline (a
// hand-drawn stroke: noisy, unevenly sampled, maybe pausing in one place). It has
// max(2, round(length / spacingMm) + 1) controls. Each input point is placed on it by its arc
// length: on the segment that fraction of the way along, and within it where evenly spaced
// controls would put it. The controls minimise the points' squared distances from their places
// plus a small weight times the controls' squared second differences, which filters the pen's
// jitter and keeps the fit well posed wherever the points leave a stretch empty. O(points) to set
// up, then a banded solve. Fails on non-finite input, fewer than two distinct points, a spacing
// that is not positive (or too fine for the stroke), and a polyline shorter than spacingMm / 2.
Result<CardinalSpline> fitCardinalSpline(const std::vector<body::Point2>& points, float spacingMm, float tension = 0.5f);

}  // namespace scanstation::garment
