#pragma once
// The body's surface from its sampled sections (thesis 5.3.5): neighbouring contours are joined
// by correspondence triangulation (Meyers et al. 1992, matching by arc length); where contours
// merge or split -- the legs into the pelvis at the crotch, the arms and the torso into the
// shoulders at the armpits, fingers into a hand -- the contours on the branching side are joined
// into one composite contour by bridges between their closest points (each bridge walked once in
// each direction), and that is triangulated against the other side; contours that end are capped.
// Every contour edge then has exactly one triangle above and one below, and every bridge one on
// each side: a closed, oriented 2-manifold by construction.

#include <cstdint>
#include <vector>

#include "scanstation/body/level_of_detail.hpp"
#include "scanstation/body/segmentation.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::body {

struct BodySurface {
  TriangleMesh mesh;
  std::vector<BodyPart> faceParts;  // per triangle
  std::vector<BodyPart> vertexParts;
};

// threads 0: one per core; the result is the same on any number.
Result<BodySurface> buildBodySurface(const SliceStack& stack, const Segmentation& segmentation, const LevelOfDetail& lod,
                                     unsigned threads = 0);

}  // namespace scanstation::body
