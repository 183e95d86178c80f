#include "scanstation/fusion/floor.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace scanstation {
namespace {

constexpr std::size_t kMinSupport = 500;
constexpr float kMaxTiltCosine = 0.99863f;  // cos 3 deg

// Least squares of y = a x + b z + c over the points within `band` of `plane`.
std::optional<FloorFit> fitOnce(std::span<const OrganisedCloud> clouds, const Plane& plane, float band) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  std::size_t support = 0;
  for (const auto& cloud : clouds) {
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      if (!cloud.isValid(i) || std::abs(plane.height(cloud.points[i])) > band) continue;
      const Eigen::Vector3d p = cloud.points[i].cast<double>();
      const Eigen::Vector3d row(p.x(), p.z(), 1.0);
      normal += row * row.transpose();
      rhs += row * p.y();
      ++support;
    }
  }
  if (support < kMinSupport) return std::nullopt;
  const Eigen::Vector3d abc = normal.ldlt().solve(rhs);
  // y - a x - b z - c = 0  ->  normal (-a, 1, -b) / |.|, offset -c / |.|
  const Eigen::Vector3d n(-abc.x(), 1.0, -abc.y());
  const double length = n.norm();
  FloorFit fit;
  fit.plane.normal = (n / length).cast<float>();
  fit.plane.offset = float(-abc.z() / length);
  fit.support = support;
  return fit;
}

}  // namespace

FloorFit fitFloor(std::span<const OrganisedCloud> clouds, float searchMm) {
  FloorFit rig;
  auto first = fitOnce(clouds, rig.plane, searchMm);
  if (!first) return rig;
  auto second = fitOnce(clouds, first->plane, searchMm / 3);
  const FloorFit& best = second ? *second : *first;
  if (best.plane.normal.y() < kMaxTiltCosine) return rig;
  return best;
}

}  // namespace scanstation
