#pragma once
// Smoothing of a garment mesh that does not shrink it: the "HC" improved Laplacian of Vollmer,
// Mencl & Müller 1999 (thesis section 6.6.1, eq. 6-18). A plain Laplacian step moves every vertex
// to the mean of its neighbours, which removes noise but also pulls a sleeve or a skirt inwards;
// HC then pushes each vertex back by the mean of its own and its neighbours' displacement, so the
// noise goes and the girth stays.

#include <cstddef>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

struct SmoothingOptions {
  int iterations = 5;
  // Weight of the original positions o against the previous ones q in the difference
  // b = p - (alpha o + (1 - alpha) q): 0 follows the last iteration, 1 always pulls back to the input.
  float alpha = 0.0f;
  // Weight of a vertex's own difference against its neighbours' mean in the push-back.
  float beta = 0.5f;
  // Empty, or one flag per vertex: true keeps that vertex where it is (a garment's hem and neck
  // lines, vertices pinned to the body). Vertices on a boundary edge are always kept.
  std::vector<bool> fixed = {};
};

struct SmoothingReport {
  std::size_t movableVertices = 0;
  std::size_t fixedVertices = 0;  // boundary, masked, or on no triangle
  float maxDisplacementMm = 0;    // of any vertex from where it started
};

// Moves the movable vertices of `mesh` in place; the triangles are untouched. A mesh without
// triangles is a no-op (nothing to smooth). Fails with InvalidInput, leaving `mesh` as it was, on
// options out of range (iterations < 0, alpha or beta outside [0, 1], a mask of the wrong size),
// on what TriangleMesh::validate() rejects, and on a triangle that repeats a vertex or an edge
// shared by three or more triangles.
Result<SmoothingReport> smoothMesh(TriangleMesh& mesh, const SmoothingOptions& options = {});

}  // namespace scanstation
