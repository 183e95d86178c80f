#pragma once
// Penetration detection and response between layers (thesis 6.8, eq. 6-20 and 6-21): the body
// is the innermost layer, each garment one more, and a garment is checked against the layer
// right under it. A garment vertex inside that layer, or nearer than sigma outside it, is moved
// out along the layer's normal to sigma outside it (|d| + sigma). Then the other way round: a
// vertex of the layer beneath that pokes through the garment pushes the garment's triangle there
// out by as much. Edge vertices (the hem, the waistband) move only across, never up or down, so
// an edge stays at the height it was set to.

#include <cstddef>
#include <vector>

#include "scanstation/mesh/mesh_distance.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::garment {

// The surface a garment must stay outside: its mesh (triangles facing outward), and its
// distance query, built once.
struct Layer {
  const TriangleMesh* mesh = nullptr;
  const MeshDistanceQuery* distance = nullptr;
  // Which of its vertices the garment covers (empty: all within the garment's height); the
  // others -- a hand hanging beside a shirt -- may lie outside the garment.
  std::vector<std::uint8_t> covered;
};

struct PenetrationReport {
  std::size_t garmentVerticesMoved = 0;  // that were inside the layer or within sigma of it
  std::size_t layerVerticesThrough = 0;  // of the layer, that poked through the garment
  float deepestMm = 0;                   // the deepest garment vertex inside the layer
};

// A layer vertex pokes through when it is outside the garment's volume (the garment closed over
// its openings) -- not merely outside the nearest triangle: a sleeve's inner side lies against
// the shirt's flank, and an arm just outside the one is inside the other. `threads` 0: one per core.
Result<PenetrationReport> resolvePenetration(TriangleMesh& garment, const Layer& under, float sigmaMm, unsigned threads = 0);

// Which of `points` are inside the volume of `mesh` (a garment, closed over its level openings;
// or a closed body).
std::vector<std::uint8_t> insideVolume(const TriangleMesh& mesh, const std::vector<Eigen::Vector3f>& points);

// The garment's vertices on its openings' edges.
std::vector<std::uint8_t> edgeVertices(const TriangleMesh& mesh);

}  // namespace scanstation::garment
