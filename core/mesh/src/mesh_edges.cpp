#include "mesh_edges.hpp"

#include <algorithm>
#include <numeric>
#include <string>

namespace scanstation::detail {
namespace {

std::uint32_t corner(const TriangleMesh& mesh, std::uint32_t halfEdge, std::uint32_t offset) {
  return mesh.triangles[halfEdge / 3][(halfEdge % 3 + offset) % 3];
}
std::uint32_t fromOf(const TriangleMesh& mesh, std::uint32_t h) { return corner(mesh, h, 0); }
std::uint32_t toOf(const TriangleMesh& mesh, std::uint32_t h) { return corner(mesh, h, 1); }
std::uint32_t oppositeOf(const TriangleMesh& mesh, std::uint32_t h) { return corner(mesh, h, 2); }

Status checkProperTriangles(const TriangleMesh& mesh) {
  // Three half-edges per triangle must be numbered in 32 bits.
  if (mesh.triangles.size() > kNoVertex / 3)
    return fail(ErrorCode::InvalidInput, std::to_string(mesh.triangles.size()) + " triangles are more than " +
                                             std::to_string(kNoVertex / 3) + " that this pass can number");
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& [a, b, c] = mesh.triangles[f];
    if (a == b || b == c || a == c)
      return fail(ErrorCode::InvalidInput, "triangle " + std::to_string(f) + " repeats vertex " +
                                               std::to_string(a == b || a == c ? a : b) +
                                               " (degenerate: remove it before refining)");
  }
  return {};
}

}  // namespace

std::vector<bool> MeshEdges::boundaryVertices() const {
  std::vector<bool> onBoundary(firstNeighbour.size() - 1, false);
  for (std::size_t e = 0; e < ends.size(); ++e) {
    if (isBoundary(e)) onBoundary[ends[e][0]] = onBoundary[ends[e][1]] = true;
  }
  return onBoundary;
}

Result<MeshEdges> buildMeshEdges(const TriangleMesh& mesh) {
  if (auto valid = mesh.validate(); !valid) return fail(valid.error());
  if (auto proper = checkProperTriangles(mesh); !proper) return fail(proper.error());
  const std::size_t vertexCount = mesh.vertices.size();
  const auto halfEdgeCount = static_cast<std::uint32_t>(3 * mesh.triangles.size());
  const auto lowOf = [&](std::uint32_t h) { return std::min(fromOf(mesh, h), toOf(mesh, h)); };
  const auto highOf = [&](std::uint32_t h) { return std::max(fromOf(mesh, h), toOf(mesh, h)); };

  // Half-edges bucketed under their smaller end (a counting sort), each as (larger end << 32 | id)
  // so that sorting a bucket groups an edge's half-edges with no lookups.
  std::vector<std::uint32_t> first(vertexCount + 1, 0);
  for (std::uint32_t h = 0; h < halfEdgeCount; ++h) ++first[lowOf(h) + 1];
  std::partial_sum(first.begin(), first.end(), first.begin());
  std::vector<std::uint64_t> bucketed(halfEdgeCount);
  {
    std::vector<std::uint32_t> next(first.begin(), first.end() - 1);
    for (std::uint32_t h = 0; h < halfEdgeCount; ++h) bucketed[next[lowOf(h)]++] = std::uint64_t{highOf(h)} << 32 | h;
  }
  const auto high = [](std::uint64_t entry) { return static_cast<std::uint32_t>(entry >> 32); };
  const auto id = [](std::uint64_t entry) { return static_cast<std::uint32_t>(entry); };

  // Within a bucket (a handful of half-edges), those with the same larger end are one edge.
  MeshEdges edges;
  edges.ofHalfEdge.resize(halfEdgeCount);
  edges.ends.reserve(halfEdgeCount / 2 + vertexCount);
  edges.opposite.reserve(edges.ends.capacity());
  for (std::size_t v = 0; v < vertexCount; ++v) {
    const auto begin = bucketed.begin() + first[v], end = bucketed.begin() + first[v + 1];
    std::sort(begin, end);
    for (auto run = begin; run != end;) {
      auto runEnd = run;
      while (runEnd != end && high(*runEnd) == high(*run)) ++runEnd;
      if (runEnd - run > 2)
        return fail(ErrorCode::InvalidInput, "edge " + std::to_string(v) + "-" + std::to_string(high(*run)) +
                                                 " is shared by " + std::to_string(runEnd - run) +
                                                 " triangles (non-manifold)");
      const auto e = static_cast<std::uint32_t>(edges.ends.size());
      edges.ends.push_back({static_cast<std::uint32_t>(v), high(*run)});
      edges.opposite.push_back(
          {oppositeOf(mesh, id(*run)), runEnd - run == 2 ? oppositeOf(mesh, id(run[1])) : kNoVertex});
      for (auto h = run; h != runEnd; ++h) edges.ofHalfEdge[id(*h)] = e;
      run = runEnd;
    }
  }

  // Neighbours: the other end of each edge, in compressed rows.
  edges.firstNeighbour.assign(vertexCount + 1, 0);
  for (const auto& [a, b] : edges.ends) ++edges.firstNeighbour[a + 1], ++edges.firstNeighbour[b + 1];
  std::partial_sum(edges.firstNeighbour.begin(), edges.firstNeighbour.end(), edges.firstNeighbour.begin());
  edges.neighbours.resize(edges.firstNeighbour.back());
  std::vector<std::uint32_t> next(edges.firstNeighbour.begin(), edges.firstNeighbour.end() - 1);
  for (const auto& [a, b] : edges.ends) {
    edges.neighbours[next[a]++] = b;
    edges.neighbours[next[b]++] = a;
  }
  return edges;
}

}  // namespace scanstation::detail
