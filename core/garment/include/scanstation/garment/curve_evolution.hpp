#pragma once
// Garment cross-sections as discrete curves that evolve (thesis 6.4): each point's normal from the
// gradient of the curve between its neighbours (eq. 6-4 to 6-7), its signed curvature (6-8 to
// 6-10) and the curve's energy (6-11); and the two motions of 6.4.3 (eq. 6-13 to 6-17) -- hollows
// filled by moving only their concave points, at a speed in proportion to their curvature, until
// the tension's thresholds are met (the back of a garment spanning the spine, as cloth does); and
// a wavefront that grows outward at constant speed (Huygens), which makes a skirt's or coat's flare.
//
// Curves are closed rings, counter-clockwise in a horizontal section's (z, x), as the body's are.

#include <functional>
#include <vector>

#include "scanstation/body/section.hpp"

namespace scanstation::garment {

using Ring = std::vector<body::Point2>;

// Unit outward normals: the perpendicular of the gradient between each point's two neighbours.
std::vector<body::Point2> curveNormals(const Ring& ring);

// Per point, 2 sin(beta / 2) / sqrt(|v1| |v2|), beta the turn between the edges in and out;
// positive where the ring turns counter-clockwise (convex), negative in a hollow. Per millimetre.
std::vector<float> signedCurvatures(const Ring& ring);

// The sum of the squared curvatures.
float curveEnergy(const std::vector<float>& curvatures);

// How taut cloth spans the body's hollows: 1 spans every hollow (the hull), 0 follows the body.
struct ShapeTension {
  float tension = 0.8f;
  int maxSteps = 400;

  // Concave points that bend more than this (per mm) are the ones that move.
  float curvatureThreshold() const;
};

// Moves the interested points -- those more concave than the threshold -- outward by their
// curvature times a step each iteration, until none is left, or the energy of the ring's hollows
// (the sum of their squared curvatures) is down to what the threshold would allow at every point
// -- one sharp crease may then remain in an otherwise smooth ring -- or maxSteps.
Ring fillHollows(Ring ring, const ShapeTension& tension);

// Grows a ring outward, each point at its own constant speed, until it has travelled the
// distance `distance(point, normal)` gives it at the start; in steps of at most `stepMm`, with the
// normals taken again after each.
Ring growRing(Ring ring, const std::function<float(const body::Point2& point, const body::Point2& normal)>& distance, float stepMm);

}  // namespace scanstation::garment
