#pragma once
// A garment's cross-sections: a body section's convex hull (a garment spans the body's hollows
// as a tape does) offset outward by the ease, sampled evenly; and the separation of two such
// rings of one level that the ease has made overlap (a sleeve and the shirt's side under an arm,
// two trouser legs under the crotch).

#include <vector>

#include "scanstation/garment/curve_evolution.hpp"

namespace scanstation::garment {

// The hull of `points` grown by `ease` (its corners rounded), with points about `edgeMm` apart.
// Empty if the points span no area.
Ring offsetHull(const std::vector<body::Point2>& points, float ease, float edgeMm);

// Points spaced evenly along a closed convex ring, at least 12 and about `edgeMm` apart.
Ring resampleRing(const Ring& ring, float edgeMm);

// Whether two convex rings, each grown by gap / 2, overlap.
bool ringsOverlap(const Ring& a, const Ring& b, float gap);

// Two rings of one level that overlap, each with the body section it was grown from.
struct RingAround {
  Ring& ring;
  const std::vector<body::Point2>& body;
};

// Moves `mover` away from `fixed` (by at most `maxShift`) until they are `gap` apart; what still
// overlaps is cut off flat along a line between them, which is kept `clearance` clear of both
// body sections: the fixed ring keeps all of its ease if the gap between the bodies allows.
void separateFrom(RingAround mover, RingAround fixed, float maxShift, float gap, float clearance, float edgeMm);

// Moves two rings apart, each by half (at most `maxShift`), then cuts both flat along the middle
// of the gap between their body sections.
void separateMutually(RingAround a, RingAround b, float maxShift, float gap, float edgeMm);

}  // namespace scanstation::garment
