#pragma once
// Sketches as a person draws them round a body, for the sketched-garment tests and benchmark:
// first the outline intended for a garment of each category (smooth curves that follow the body's
// front view at a hand's distance, flaring where the garment does), then those curves as a hand
// draws them -- wobbling and jittered, unevenly sampled, overshooting with a hook at the end, some
// in two strokes with a gap, some backwards, in any order, one side in a single stroke that turns
// at the cuff and the armpit.

#include <vector>

#include "scanstation/garment/dress_form.hpp"
#include "scanstation/garment/sketch_strokes.hpp"

namespace scanstation::test {

using Polyline = std::vector<body::Point2>;

struct IntendedOutline {
  std::vector<Polyline> sides;  // the silhouette: the trunk's two sides, each sleeve's two
  std::vector<Polyline> edges;  // hems, necklines, cuffs
  std::vector<Polyline> straps; // a strapped dress's straps' edges, up over the shoulders
  bool oneStrokeSide = false;   // draw the high-x sleeve and trunk side as one stroke
};

IntendedOutline intendedOutline(garment::SketchCategory category, const garment::DressForm& form);

garment::Sketch handDrawn(garment::SketchCategory category, const IntendedOutline& outline, unsigned seed);

}  // namespace scanstation::test
