#pragma once
// Surfaces woven from stacks of closed horizontal rings (thesis 5.3.5): neighbouring rings are
// joined by correspondence triangulation (Meyers et al. 1992; the least-area tiling of Fuchs,
// Kedem & Uselton); where rings merge or split -- legs into a pelvis, arms and torso into the
// shoulders -- the rings on the branching side are first joined into one composite ring by flat
// bridges between their closest points. Every ring edge then has one triangle above and one
// below, and every bridge one on each side. With the ends capped the result is a closed,
// oriented 2-manifold (the body); left open, each ring with nothing above or below is a boundary
// loop (a garment's neck, hem and sleeve ends).

#include <cstdint>
#include <vector>

#include "scanstation/body/section.hpp"
#include "scanstation/body/slice_stack.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::body {

struct RingLevel {
  float y = 0;
  std::vector<std::vector<Point2>> rings;  // each counter-clockwise, in the section's (z, x)
};

struct RingStack {
  std::vector<RingLevel> levels;
  std::vector<std::vector<SliceLink>> links;  // links[k]: rings of level k joined to rings of level k + 1
};

struct RingPoint {
  std::uint32_t level = 0, ring = 0, point = 0;
};

struct WovenRings {
  TriangleMesh mesh;
  std::vector<RingPoint> origins;  // per vertex: the ring point it is
};

enum class RingEnds { Capped, Open };

// Rings linked to nothing are left out. Threads 0: one per core; the result is the same on any
// number. Vertices are numbered level by level, ring by ring.
WovenRings weaveRings(const RingStack& stack, RingEnds ends, unsigned threads = 0);

}  // namespace scanstation::body
