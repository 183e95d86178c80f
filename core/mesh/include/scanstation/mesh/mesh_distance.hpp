#pragma once
// Closest points on, and unsigned distances to, a triangle mesh: for measuring a scan's
// accuracy against the ground-truth mesh and for garment penetration tests. The solver is
// built once from a mesh (an Embree BVH) and then answers any number of queries, from any
// number of threads. Millimetres, as everywhere.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>

#include "scanstation/common/error.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

// The point of triangle (a, b, c) nearest to p, exact up to float rounding (the Voronoi
// region test: a vertex, an edge or the face interior). A degenerate triangle (zero area:
// coincident or collinear corners) is treated as the segments it collapses to, so the result
// is always finite for finite input.
Eigen::Vector3f closestPointOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                       const Eigen::Vector3f& c);

struct ClosestPoint {
  static constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();

  Eigen::Vector3f point{0, 0, 0};        // on the mesh
  std::uint32_t triangle = kNoTriangle;  // index into TriangleMesh::triangles
  float distance = 0;                    // |point - query|, unsigned
};

class MeshDistanceQuery {
 public:
  // Copies the triangles and builds the BVH (once; the mesh may then go). Rejects a mesh
  // without triangles, one that fails TriangleMesh::validate() and one with a coordinate
  // beyond 1e9 mm (ErrorCode::InvalidInput); ErrorCode::Device if Embree fails.
  static Result<MeshDistanceQuery> create(const TriangleMesh& mesh);

  MeshDistanceQuery(MeshDistanceQuery&&) noexcept;
  MeshDistanceQuery& operator=(MeshDistanceQuery&&) noexcept;
  ~MeshDistanceQuery();

  // The point of the mesh nearest to p, up to float rounding. Of triangles equally near (a
  // shared edge or vertex) any one may be named, the same one on every call. Thread-safe.
  // A non-finite p gives a NaN point and distance and kNoTriangle. Neither this nor
  // distance() may be called on a moved-from object.
  ClosestPoint closest(const Eigen::Vector3f& p) const;
  // As closest(p), but looking only nearer than `withinMm` to p: where no triangle is that
  // near (or the bound is zero or less), kNoTriangle and an infinite distance. Far points cost little, as the search prunes
  // every box beyond the bound from the start.
  ClosestPoint closest(const Eigen::Vector3f& p, float withinMm) const;
  // Unsigned distance from p to the mesh, closest(p).distance. Thread-safe.
  float distance(const Eigen::Vector3f& p) const;

 private:
  struct Impl;
  explicit MeshDistanceQuery(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scanstation
