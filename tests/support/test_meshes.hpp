#pragma once
// Closed meshes of known shape for the tests of mesh algorithms.

#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::test {

// The unit sphere: an icosahedron, each triangle split in four `levels` times; outward-facing.
TriangleMesh icosphere(int levels);

}  // namespace scanstation::test
