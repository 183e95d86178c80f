#pragma once
// The textbook surface for the benchmarks: PCL's screened Poisson reconstruction
// (pcl::Poisson<pcl::PointNormal>, Kazhdan's PoissonRecon 4) of the fused body cloud, returned
// as our mesh type. A baseline to compare our own surfaces against, never used by the product.

#include "scanstation/common/error.hpp"
#include "scanstation/mesh/point_cloud.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::bench {

struct PoissonOptions {
  int depth = 9;                // octree depth, 5 to 12; at 9 a cell of a body's box is ~4 mm
  float pointWeight = 4;        // the screening weight: how hard the surface is pulled to the points
  float samplesPerNode = 1.5f;  // points per leaf at least; more smooths noisy data
  unsigned threads = 0;         // 0 = all cores
  // Poisson closes every hole with a smooth balloon far from the data (under the feet, the top
  // of the head, the armpits). With this on, the triangles with a vertex farther than
  // trimDistanceMm from every input point are dropped, and the vertices left on no triangle.
  // Off by default: the untrimmed surface is the textbook one; a fair comparison of distances
  // reports both.
  bool trimToInput = false;
  float trimDistanceMm = 4;
};

// Reconstructs the watertight surface of the oriented points (normals as given, confidence not
// used). ErrorCode::InvalidInput: options out of range, a cloud without points, a point whose
// position or normal is not finite or whose normal is zero, points that give no surface.
// ErrorCode::InvalidState: PCL threw (out of memory, most likely); the message has its what().
// Not safe to run two at once: PCL's Poisson keeps its octree allocator in static state. PCL
// also calls exit() when its block allocator fails, which no caller can catch.
Result<TriangleMesh> poissonReconstruct(const PointCloud& cloud, const PoissonOptions& options);

}  // namespace scanstation::bench
