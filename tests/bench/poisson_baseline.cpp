#include "poisson_baseline.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/poisson.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace scanstation::bench {
namespace {

Status checkOptions(const PoissonOptions& options) {
  // PCL's octree starts at depth 5 (its min_depth); past 12 a body's octree outgrows any memory.
  if (options.depth < 5 || options.depth > 12)
    return fail(ErrorCode::InvalidInput, "Poisson depth " + std::to_string(options.depth) + " is not in 5 to 12");
  if (!std::isfinite(options.pointWeight) || options.pointWeight < 0)
    return fail(ErrorCode::InvalidInput, "Poisson point weight " + std::to_string(options.pointWeight) + " is not finite and >= 0");
  if (!std::isfinite(options.samplesPerNode) || options.samplesPerNode <= 0)
    return fail(ErrorCode::InvalidInput, "Poisson samples per node " + std::to_string(options.samplesPerNode) + " is not finite and > 0");
  if (options.threads > 1024)
    return fail(ErrorCode::InvalidInput, "Poisson threads " + std::to_string(options.threads) + " is more than 1024");
  if (options.trimToInput && !(options.trimDistanceMm >= 0.1f && options.trimDistanceMm <= 1000))
    return fail(ErrorCode::InvalidInput, "Poisson trim distance " + std::to_string(options.trimDistanceMm) + " mm is not in 0.1 to 1000");
  return {};
}

Result<pcl::PointCloud<pcl::PointNormal>::Ptr> toPcl(const PointCloud& cloud) {
  if (cloud.points.empty()) return fail(ErrorCode::InvalidInput, "Poisson of a cloud without points");
  auto out = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  out->resize(cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const auto& p = cloud.points[i];
    // PCL normalises the normals itself (confidence off), so only a zero or NaN one would poison
    // the solve: refuse those rather than get a surface of NaNs.
    if (!p.position.allFinite() || !p.normal.allFinite() || p.normal.squaredNorm() < 1e-12f)
      return fail(ErrorCode::InvalidInput, "Poisson input point " + std::to_string(i) + ": position or normal not finite, or zero normal");
    auto& q = (*out)[i];
    q.x = p.position.x(), q.y = p.position.y(), q.z = p.position.z();
    q.normal_x = p.normal.x(), q.normal_y = p.normal.y(), q.normal_z = p.normal.z();
    q.curvature = 0;
  }
  return out;
}

Result<TriangleMesh> toMesh(const pcl::PointCloud<pcl::PointNormal>& points, const std::vector<pcl::Vertices>& polygons) {
  TriangleMesh mesh;
  mesh.vertices.reserve(points.size());
  for (const auto& p : points) mesh.vertices.emplace_back(p.x, p.y, p.z);
  mesh.triangles.reserve(polygons.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& v = polygons[f].vertices;
    for (const auto index : v)
      if (index < 0 || std::size_t(index) >= points.size())
        return fail(ErrorCode::Corrupt, "Poisson output polygon " + std::to_string(f) + ": vertex " + std::to_string(index) + " out of range");
    // setManifold(true) makes PCL split larger polygons at their barycentre, so this fan only
    // covers what might slip through. Triangles that repeat a vertex have no area: dropped.
    for (std::size_t k = 2; k < v.size(); ++k) {
      const std::array<std::uint32_t, 3> t{std::uint32_t(v[0]), std::uint32_t(v[k - 1]), std::uint32_t(v[k])};
      if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) mesh.triangles.push_back(t);
    }
  }
  return mesh;
}

// The input positions bucketed in cubes of the trim distance: every point within that distance
// of a query lies in the query's cube or one of its 26 neighbours. Cube coordinates are packed
// into 21 bits each; keys that alias far-apart cubes only add candidates, which the exact
// distance test then rejects.
class PointBuckets {
 public:
  PointBuckets(const PointCloud& cloud, float distance) : cell_(distance), distance2_(distance * distance) {
    for (const auto& p : cloud.points) buckets_[key(cube(p.position))].push_back(p.position);
  }

  bool near(const Eigen::Vector3f& q) const {
    const auto c = cube(q);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = buckets_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == buckets_.end()) continue;
          for (const auto& p : it->second)
            if ((p - q).squaredNorm() <= distance2_) return true;
        }
    return false;
  }

 private:
  std::array<std::int64_t, 3> cube(const Eigen::Vector3f& p) const {
    // Clamped so that the cast cannot overflow on a stray far-away vertex.
    auto axis = [&](float v) { return std::int64_t(std::clamp(std::floor(v / cell_), -1e9f, 1e9f)); };
    return {axis(p.x()), axis(p.y()), axis(p.z())};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    constexpr std::uint64_t mask = (1u << 21) - 1;
    return (std::uint64_t(c[0]) & mask) | (std::uint64_t(c[1]) & mask) << 21 | (std::uint64_t(c[2]) & mask) << 42;
  }

  float cell_;
  float distance2_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3f>> buckets_;
};

// Drops the triangles with a vertex farther than `distance` from every input point, then the
// vertices left on no triangle (renumbering the rest in order).
TriangleMesh trimToInput(const TriangleMesh& mesh, const PointCloud& cloud, float distance) {
  const PointBuckets buckets(cloud, distance);
  std::vector<char> nearData(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) nearData[i] = buckets.near(mesh.vertices[i]);

  constexpr auto kUnused = std::uint32_t(-1);
  std::vector<std::uint32_t> renumber(mesh.vertices.size(), kUnused);
  TriangleMesh out;
  for (const auto& t : mesh.triangles) {
    if (!nearData[t[0]] || !nearData[t[1]] || !nearData[t[2]]) continue;
    std::array<std::uint32_t, 3> kept{};
    for (int k = 0; k < 3; ++k) {
      auto& index = renumber[t[k]];
      if (index == kUnused) {
        index = std::uint32_t(out.vertices.size());
        out.vertices.push_back(mesh.vertices[t[k]]);
      }
      kept[k] = index;
    }
    out.triangles.push_back(kept);
  }
  return out;
}

}  // namespace

Result<TriangleMesh> poissonReconstruct(const PointCloud& cloud, const PoissonOptions& options) {
  if (auto valid = checkOptions(options); !valid) return fail(valid.error());
  auto input = toPcl(cloud);
  if (!input) return fail(input.error());

  pcl::PointCloud<pcl::PointNormal> points;
  std::vector<pcl::Vertices> polygons;
  try {
    pcl::Poisson<pcl::PointNormal> poisson;
    poisson.setDepth(options.depth);
    poisson.setPointWeight(options.pointWeight);
    poisson.setSamplesPerNode(options.samplesPerNode);
    poisson.setThreads(int(options.threads));  // PCL takes 0 as all cores too
    poisson.setManifold(true);                  // (PCL's default) triangles only, see toMesh
    poisson.setInputCloud(*input);
    // performReconstruction, not reconstruct(): the latter first builds a kd-tree of the input
    // that Poisson never reads (time and memory for nothing).
    poisson.performReconstruction(points, polygons);
  } catch (const std::exception& e) {
    return fail(ErrorCode::InvalidState, std::string("PCL Poisson failed: ") + e.what());
  } catch (...) {
    return fail(ErrorCode::InvalidState, "PCL Poisson failed with an unknown exception");
  }
  input->reset();  // the solve is done: free the copy of the input before building the mesh

  auto mesh = toMesh(points, polygons);
  if (!mesh) return fail(mesh.error());
  if (mesh->empty()) return fail(ErrorCode::InvalidInput, "Poisson of " + std::to_string(cloud.points.size()) + " points gave no surface");
  if (options.trimToInput) *mesh = trimToInput(*mesh, cloud, options.trimDistanceMm);
  if (auto valid = mesh->validate(); !valid) return fail(valid.error().context("Poisson output"));
  return mesh;
}

}  // namespace scanstation::bench
