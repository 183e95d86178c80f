#include "scanstation/mesh/mesh_smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mesh_edges.hpp"

namespace scanstation {
namespace {

using Eigen::Vector3f;

Status checkOptions(const SmoothingOptions& options, std::size_t vertexCount) {
  if (options.iterations < 0)
    return fail(ErrorCode::InvalidInput, "smoothing iterations must be >= 0, not " + std::to_string(options.iterations));
  // The negated comparisons also reject NaN.
  if (!(options.alpha >= 0 && options.alpha <= 1))
    return fail(ErrorCode::InvalidInput, "smoothing alpha must be in [0, 1], not " + std::to_string(options.alpha));
  if (!(options.beta >= 0 && options.beta <= 1))
    return fail(ErrorCode::InvalidInput, "smoothing beta must be in [0, 1], not " + std::to_string(options.beta));
  if (!options.fixed.empty() && options.fixed.size() != vertexCount)
    return fail(ErrorCode::InvalidInput, "the fixed-vertex mask has " + std::to_string(options.fixed.size()) +
                                             " flags for " + std::to_string(vertexCount) + " vertices");
  return {};
}

// The vertices HC may move: off the boundary (thesis 6.6.1: boundary points are fixed, so a hem
// does not creep), not masked by the caller, and with neighbours to average.
std::vector<std::uint32_t> movableVertices(const detail::MeshEdges& edges, const std::vector<bool>& mask) {
  const std::vector<bool> onBoundary = edges.boundaryVertices();
  std::vector<std::uint32_t> movable;
  for (std::uint32_t v = 0; v < onBoundary.size(); ++v) {
    if (!onBoundary[v] && (mask.empty() || !mask[v]) && !edges.neighboursOf(v).empty()) movable.push_back(v);
  }
  return movable;
}

template <typename Values>
Vector3f neighbourMean(const detail::MeshEdges& edges, std::uint32_t v, const Values& values) {
  Vector3f sum = Vector3f::Zero();
  const auto neighbours = edges.neighboursOf(v);
  for (auto j : neighbours) sum += values[j];
  return sum / static_cast<float>(neighbours.size());
}

}  // namespace

Result<SmoothingReport> smoothMesh(TriangleMesh& mesh, const SmoothingOptions& options) {
  if (auto valid = checkOptions(options, mesh.vertices.size()); !valid) return fail(valid.error());
  SmoothingReport report;
  if (mesh.triangles.empty()) {
    report.fixedVertices = mesh.vertices.size();
    return report;
  }
  auto edges = detail::buildMeshEdges(mesh);
  if (!edges) return fail(edges.error().context("smoothing"));
  const std::vector<std::uint32_t> movable = movableVertices(*edges, options.fixed);
  report.movableVertices = movable.size();
  report.fixedVertices = mesh.vertices.size() - movable.size();

  // o: the input, q: the previous iteration, p: this one (in place), b: the differences. A fixed
  // vertex keeps p = q = o, so its b stays zero and it pulls its neighbours back to nothing.
  std::vector<Vector3f>& p = mesh.vertices;
  const std::vector<Vector3f> o = p;
  std::vector<Vector3f> q(p.size());
  std::vector<Vector3f> b(p.size(), Vector3f::Zero());
  const float alpha = options.alpha, beta = options.beta;
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    q = p;
    for (auto i : movable) {
      p[i] = neighbourMean(*edges, i, q);
      b[i] = p[i] - (alpha * o[i] + (1 - alpha) * q[i]);
    }
    for (auto i : movable) p[i] -= beta * b[i] + (1 - beta) * neighbourMean(*edges, i, b);
  }
  for (auto i : movable) report.maxDisplacementMm = std::max(report.maxDisplacementMm, (p[i] - o[i]).norm());
  return report;
}

}  // namespace scanstation
