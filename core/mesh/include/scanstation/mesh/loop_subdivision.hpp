#pragma once
// Loop subdivision of a garment mesh (thesis section 6.6.2, eq. 6-19): each level splits every
// triangle into four and moves the vertices by Loop's masks, so a coarse garment becomes a smooth,
// dense one. Boundaries are interpolated, not approximated: the usual boundary rule (the cubic
// B-spline masks 1/8-3/4-1/8 and 1/2-1/2, which OpenMesh's Subdivider::Uniform::LoopT uses) pulls
// a boundary inwards, and a garment's hem must stay where it was set.

#include <cstdint>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

// Where a new vertex on a boundary edge goes. Old boundary vertices never move under either.
enum class LoopBoundaryRule {
  // The edge's midpoint: the boundary stays exactly the input's polyline, corners included.
  Midpoint,
  // The interpolating 4-point rule (-1/16, 9/16, 9/16, -1/16 along the boundary loop): a smooth
  // curve through the input's boundary vertices, within the polyline's sagitta of it where the
  // boundary is smooth; a planar boundary stays in its plane, but a sharp corner overshoots.
  FourPoint,
};

struct SubdividedMesh {
  TriangleMesh mesh;
  // Per triangle of `mesh`: the input triangle it lies in, so per-face labels (a garment's
  // material, a body part) carry over.
  std::vector<std::uint32_t> faceOrigin;
};

// `levels` Loop levels: the result has 4^levels times the input's triangles, each turning the same
// way as the one it came from; the input's vertices keep their indices (moved by the vertex mask,
// or not at all on a boundary), new ones follow. Interior: vertex mask (1 - n beta) v + beta sum of
// the n neighbours, beta = (5/8 - (3/8 + 1/4 cos(2 pi / n))^2) / n; edge mask 3/8, 3/8, 1/8, 1/8.
// `fixed` (empty, or a flag per input vertex): vertices that keep their positions at every level,
// as boundary ones do (a garment's rings at the levels it hangs from).
// An edge-manifold mesh stays one, with the same boundary loops. levels == 0 returns the input
// with the identity origin map; a mesh without triangles comes back as it is.
// Fails with InvalidInput on levels < 0 or a result too large to index in 32 bits, on what
// TriangleMesh::validate() rejects, on a triangle that repeats a vertex, on an edge shared by three
// or more triangles and on a vertex whose triangles do not form one fan (non-manifold).
Result<SubdividedMesh> loopSubdivide(const TriangleMesh& mesh, int levels, LoopBoundaryRule boundary = LoopBoundaryRule::Midpoint,
                                     const std::vector<std::uint8_t>& fixed = {});

}  // namespace scanstation
