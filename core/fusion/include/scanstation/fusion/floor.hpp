#pragma once
// The platform's floor: Y = 0 by the rig's definition, refined by a least-squares plane fit
// to the points near it (a platform sags, a rig is levelled only so well).

#include <Eigen/Core>
#include <span>

#include "scanstation/scan/triangulate.hpp"

namespace scanstation {

struct Plane {
  Eigen::Vector3f normal{0, 1, 0};  // unit, pointing up
  float offset = 0;                 // normal . p + offset = signed height of p above the plane
  float height(const Eigen::Vector3f& p) const { return normal.dot(p) + offset; }
};

struct FloorFit {
  Plane plane;
  std::size_t support = 0;  // points the fit used; 0: none near the floor, the rig's plane is kept
};

// Fits the floor to points within `searchMm` of Y = 0, twice (the second time only to the
// first fit's inliers), and keeps Y = 0 when too few points or a tilted result (> 3 deg).
FloorFit fitFloor(std::span<const OrganisedCloud> clouds, float searchMm = 15);

}  // namespace scanstation
