#pragma once
// A look at a garment mesh's openings, for the garment tests.

#include <cstdint>
#include <vector>

#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::garment::test {

// The boundary loops of a mesh, each as its vertices.
std::vector<std::vector<std::uint32_t>> boundaryLoops(const TriangleMesh& mesh);

}  // namespace scanstation::garment::test
