#pragma once
// What the synthesiser's heads look at: the body on the scan platform, in a ray-casting
// structure built once (Embree BVH) and queried by many threads.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

enum class SurfaceKind { Body, Platform };

struct SurfaceHit {
  float distance = 0;
  SurfaceKind kind = SurfaceKind::Body;
  Eigen::Vector3f point;
  Eigen::Vector3f normal;          // shading normal, facing the ray's origin
  Eigen::Vector3f geometricNormal; // of the triangle, facing the ray's origin
};

class SynthScene {
 public:
  // The platform is a disc of `platformRadiusMm` on the floor (Y = 0).
  static Result<SynthScene> create(const TriangleMesh& body, float platformRadiusMm);
  SynthScene(SynthScene&&) noexcept;
  SynthScene& operator=(SynthScene&&) noexcept;
  ~SynthScene();

  // Thread-safe.
  std::optional<SurfaceHit> intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction) const;
  // Is anything between `from` and `to` (exclusive of both ends)? Thread-safe.
  bool occluded(const Eigen::Vector3f& from, const Eigen::Vector3f& to) const;
  const AxisAlignedBox& bodyBounds() const;

 private:
  struct Impl;
  explicit SynthScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scanstation
