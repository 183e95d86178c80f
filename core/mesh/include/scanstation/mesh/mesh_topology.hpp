#pragma once
// Topology checks of a triangle mesh: is it a closed, consistently oriented 2-manifold (what a
// body mesh must be before volumes, girths or garments mean anything), and if not, what is wrong
// and how much of it. Counts are exact (combinatorial, from the indices); only "zero area" looks
// at coordinates.

#include <cstddef>
#include <string>

#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

struct MeshTopologyReport {
  std::size_t vertices = 0;             // vertices used by at least one triangle
  std::size_t faces = 0;                // triangles, all of them
  std::size_t edges = 0;                // distinct undirected edges of the non-degenerate triangles
  std::size_t boundaryEdges = 0;        // edges with one face
  std::size_t nonManifoldEdges = 0;     // edges with 3+ faces
  std::size_t nonManifoldVertices = 0;  // vertices whose faces do not form one edge-connected fan
  std::size_t inconsistentEdges = 0;    // edges of two faces that traverse it in the same direction
  std::size_t degenerateFaces = 0;      // a repeated (or out-of-range) index, or zero area
  std::size_t components = 0;           // groups of faces connected through shared vertices
  long eulerCharacteristic = 0;         // vertices - edges + faces

  // No boundary, nothing non-manifold, inconsistent or degenerate, and at least one face.
  bool closedOrientedManifold() const;
  // One line: "closed oriented 2-manifold, genus 0" or the defects,
  // e.g. "3 boundary edges, 1 non-manifold vertex".
  std::string describe() const;
};

// Expects a mesh that passes TriangleMesh::validate(); a triangle with an out-of-range index is
// counted degenerate and otherwise ignored rather than read. Degenerate triangles with a repeated
// index take no part in edges, fans or orientation (they have no proper edges); zero-area ones
// with three distinct corners do.
MeshTopologyReport analyseTopology(const TriangleMesh& mesh);

// Signed enclosed volume in mm^3 by the divergence theorem: positive when the triangles are
// counter-clockwise seen from outside. Meaningful for closed meshes only (for an open one it
// depends on where the origin is).
double enclosedVolume(const TriangleMesh& mesh);

}  // namespace scanstation
