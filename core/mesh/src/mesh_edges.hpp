#pragma once
// Internal to core/mesh: the undirected edges of a triangle mesh and each vertex's neighbours,
// what the refinement passes (HC smoothing, Loop subdivision) walk. Built by bucketing half-edges
// under their smaller end, so it costs a few linear passes over flat arrays and no global sort:
// a Loop level rebuilds it for a mesh four times the size of the last.

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::detail {

inline constexpr std::uint32_t kNoVertex = std::numeric_limits<std::uint32_t>::max();

struct MeshEdges {
  // Per edge: its two ends (smaller index first), and the third corner of each triangle on it;
  // opposite[e][1] is kNoVertex on a boundary edge (one triangle).
  std::vector<std::array<std::uint32_t, 2>> ends;
  std::vector<std::array<std::uint32_t, 2>> opposite;
  // Per half-edge 3 f + i (corner i to corner i + 1 of triangle f): its edge.
  std::vector<std::uint32_t> ofHalfEdge;
  // Per vertex, its neighbours in compressed rows: those of v are neighbours[firstNeighbour[v] ..
  // firstNeighbour[v + 1]).
  std::vector<std::uint32_t> firstNeighbour;
  std::vector<std::uint32_t> neighbours;

  bool isBoundary(std::size_t edge) const { return opposite[edge][1] == kNoVertex; }
  std::span<const std::uint32_t> neighboursOf(std::uint32_t vertex) const {
    return std::span(neighbours).subspan(firstNeighbour[vertex], firstNeighbour[vertex + 1] - firstNeighbour[vertex]);
  }
  // Per vertex, whether it lies on a boundary edge.
  std::vector<bool> boundaryVertices() const;
};

// Fails with InvalidInput on what the refinement passes cannot work on: what
// TriangleMesh::validate() rejects, a triangle that repeats a vertex (it has no proper edges),
// and an edge shared by three or more triangles (no one surface to follow across it).
Result<MeshEdges> buildMeshEdges(const TriangleMesh& mesh);

}  // namespace scanstation::detail
