#include "scanstation/mesh/loop_subdivision.hpp"

// Why not OpenMesh's Subdivider::Uniform::LoopT (the library DESIGN.md names for subdivision):
// at a boundary it uses the approximating cubic B-spline rule, old boundary vertices moving to
// (v_prev + 6 v + v_next) / 8 and new ones at the edge midpoints. On an open tube of radius 150 mm
// with 24 segments around, one level pulls every old boundary vertex 1.28 mm inwards (150 (1 -
// (6 + 2 cos 15°) / 8)), and each further level pulls again: a hem that shrinks. It also keeps no
// map from new faces to old ones. So the scheme is written here on TriangleMesh, with an
// interpolating boundary rule, over flat arrays (see mesh_edges.hpp).

#include <cmath>
#include <numbers>
#include <string>

#include "mesh_edges.hpp"
#include "scanstation/mesh/mesh_topology.hpp"

namespace scanstation {
namespace {

using Eigen::Vector3f;
using detail::kNoVertex;
using detail::MeshEdges;

// Fails unless `levels` levels of `mesh` can be numbered in 32 bits (three half-edges per
// triangle, as mesh_edges.hpp numbers them): each level adds a vertex per edge, doubles the edges
// and adds three per triangle, and quadruples the triangles.
Status checkLevels(const TriangleMesh& mesh, int levels) {
  if (levels < 0) return fail(ErrorCode::InvalidInput, "subdivision levels must be >= 0, not " + std::to_string(levels));
  double vertices = double(mesh.vertices.size()), edges = 3.0 * double(mesh.triangles.size());
  double triangles = double(mesh.triangles.size());
  for (int level = 0; level < levels; ++level) {
    vertices += edges;
    edges = 2 * edges + 3 * triangles;
    triangles *= 4;
    if (vertices >= kNoVertex || 3 * triangles >= kNoVertex)
      return fail(ErrorCode::InvalidInput, std::to_string(levels) + " subdivision levels of " +
                                               std::to_string(mesh.triangles.size()) +
                                               " triangles are too many to index in 32 bits");
  }
  return {};
}

// Loop's vertex weight beta(n) for valence n, cached: a mesh has few distinct valences.
class LoopWeights {
 public:
  float operator()(std::size_t valence) {
    while (beta_.size() <= valence) {
      const double n = double(beta_.size());
      const double c = 3.0 / 8.0 + std::cos(2.0 * std::numbers::pi / n) / 4.0;
      beta_.push_back(n == 0 ? 0.0f : float((5.0 / 8.0 - c * c) / n));
    }
    return beta_[valence];
  }

 private:
  std::vector<float> beta_;
};

// Per vertex, its two neighbours along its boundary loop (kNoVertex off the boundary).
Result<std::vector<std::array<std::uint32_t, 2>>> boundaryNeighbours(const MeshEdges& edges) {
  std::vector<std::array<std::uint32_t, 2>> along(edges.firstNeighbour.size() - 1, {kNoVertex, kNoVertex});
  const auto link = [&](std::uint32_t v, std::uint32_t to) -> Status {
    auto& slot = along[v][0] == kNoVertex ? along[v][0] : along[v][1];
    if (slot != kNoVertex)
      return fail(ErrorCode::InvalidInput, "vertex " + std::to_string(v) + " lies on more than two boundary edges (non-manifold)");
    slot = to;
    return {};
  };
  for (std::size_t e = 0; e < edges.ends.size(); ++e) {
    if (!edges.isBoundary(e)) continue;
    const auto [a, b] = edges.ends[e];
    if (auto linked = link(a, b); !linked) return fail(linked.error());
    if (auto linked = link(b, a); !linked) return fail(linked.error());
  }
  return along;
}

std::uint32_t otherThan(const std::array<std::uint32_t, 2>& pair, std::uint32_t v) {
  return pair[0] == v ? pair[1] : pair[0];
}

// One level: old vertices (moved) keep their indices, edge e's new vertex is vertexCount + e.
Status refineOnce(const TriangleMesh& coarse, const MeshEdges& edges, LoopBoundaryRule rule, const std::vector<std::uint8_t>& fixed,
                  LoopWeights& weights, TriangleMesh& fine) {
  auto along = boundaryNeighbours(edges);
  if (!along) return fail(along.error());
  const auto& p = coarse.vertices;
  const auto vertexCount = static_cast<std::uint32_t>(p.size());

  // Written in order with push_back, not resized and overwritten: no pass that only zeroes memory.
  fine.vertices.clear();
  fine.vertices.reserve(p.size() + edges.ends.size());
  for (std::uint32_t v = 0; v < vertexCount; ++v) {
    const auto neighbours = edges.neighboursOf(v);
    // Boundary vertices stay: the hem is interpolated. So do vertices on no triangle, and those
    // the caller fixed.
    if ((*along)[v][0] != kNoVertex || neighbours.empty() || (v < fixed.size() && fixed[v])) {
      fine.vertices.push_back(p[v]);
      continue;
    }
    Vector3f sum = Vector3f::Zero();
    for (auto j : neighbours) sum += p[j];
    const float beta = weights(neighbours.size());
    fine.vertices.push_back((1 - float(neighbours.size()) * beta) * p[v] + beta * sum);
  }
  for (std::size_t e = 0; e < edges.ends.size(); ++e) {
    const auto [a, b] = edges.ends[e];
    const auto [c, d] = edges.opposite[e];
    if (!edges.isBoundary(e)) {
      fine.vertices.push_back(0.375f * (p[a] + p[b]) + 0.125f * (p[c] + p[d]));
    } else if (rule == LoopBoundaryRule::Midpoint) {
      fine.vertices.push_back(0.5f * (p[a] + p[b]));
    } else {
      const auto beforeA = otherThan((*along)[a], b), afterB = otherThan((*along)[b], a);
      fine.vertices.push_back(0.5625f * (p[a] + p[b]) - 0.0625f * (p[beforeA] + p[afterB]));
    }
  }

  // Each triangle into four, turning the same way: three at its corners, one in the middle.
  fine.triangles.clear();
  fine.triangles.reserve(4 * coarse.triangles.size());
  for (std::size_t f = 0; f < coarse.triangles.size(); ++f) {
    const auto [a, b, c] = coarse.triangles[f];
    const std::uint32_t ab = vertexCount + edges.ofHalfEdge[3 * f], bc = vertexCount + edges.ofHalfEdge[3 * f + 1],
                        ca = vertexCount + edges.ofHalfEdge[3 * f + 2];
    fine.triangles.insert(fine.triangles.end(), {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
  }
  return {};
}

}  // namespace

Result<SubdividedMesh> loopSubdivide(const TriangleMesh& mesh, int levels, LoopBoundaryRule boundary, const std::vector<std::uint8_t>& fixed) {
  if (auto valid = checkLevels(mesh, levels); !valid) return fail(valid.error());
  if (!fixed.empty() && fixed.size() != mesh.vertices.size())
    return fail(ErrorCode::InvalidInput, "loop subdivision: " + std::to_string(fixed.size()) + " fixed flags for " +
                                             std::to_string(mesh.vertices.size()) + " vertices");
  auto edges = detail::buildMeshEdges(mesh);
  if (!edges) return fail(edges.error().context("loop subdivision"));
  // A vertex where two fans touch has no one ring for the vertex mask. Levels keep manifoldness,
  // so the input is the only mesh to check.
  if (const auto topology = analyseTopology(mesh); topology.nonManifoldVertices > 0)
    return fail(ErrorCode::InvalidInput, "loop subdivision: " + std::to_string(topology.nonManifoldVertices) +
                                             " vertices whose triangles do not form one fan (non-manifold)");

  SubdividedMesh result{mesh, {}};
  LoopWeights weights;
  TriangleMesh fine;
  for (int level = 0; level < levels; ++level) {
    const std::string where = "loop subdivision, level " + std::to_string(level + 1);
    if (level > 0) edges = detail::buildMeshEdges(result.mesh);
    if (!edges) return fail(edges.error().context(where));
    if (auto refined = refineOnce(result.mesh, *edges, boundary, fixed, weights, fine); !refined)
      return fail(refined.error().context(where));
    std::swap(result.mesh, fine);
  }
  // Each level puts triangle f's children at 4 f .. 4 f + 3, so triangle t of the result lies in
  // input triangle t / 4^levels.
  result.faceOrigin.resize(result.mesh.triangles.size());
  for (std::size_t t = 0; t < result.faceOrigin.size(); ++t)
    result.faceOrigin[t] = static_cast<std::uint32_t>(t >> (2 * levels));
  return result;
}

}  // namespace scanstation
