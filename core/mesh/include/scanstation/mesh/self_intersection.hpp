#pragma once
// Self-intersections of a triangle mesh: a body mesh that passes through itself (an arm into the
// torso, a fold in the crotch) gives wrong volumes and girths and traps garments.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

struct SelfIntersection {
  std::uint32_t faceA, faceB;  // triangle indices, faceA < faceB
};

// Pairs of triangles that intersect. Triangles that share corners (by index) always touch there,
// so they count only where they meet beyond what they share: two sharing an edge only when they
// fold onto each other (coplanar, interiors overlapping), two sharing one corner when they cross
// or overlap elsewhere. Triangles sharing no corner count as soon as they touch, so a mesh with
// duplicated (unwelded) vertices reports its seams. Degenerate triangles (a repeated or
// out-of-range index, zero area) are skipped; analyseTopology counts them.
//
// Stops after `limit` pairs; the result is sorted by (faceA, faceB). Double precision on the
// float corners: touching and coplanar cases are decided up to rounding.
std::vector<SelfIntersection> findSelfIntersections(const TriangleMesh& mesh, std::size_t limit = 100);

}  // namespace scanstation
