#pragma once
// The project's one mesh type for exchange between stages: an indexed triangle list in
// millimetres. Algorithms that need connectivity build their own structure from it.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "scanstation/common/error.hpp"

namespace scanstation {

struct AxisAlignedBox {
  Eigen::Vector3f min{0, 0, 0};
  Eigen::Vector3f max{0, 0, 0};
  Eigen::Vector3f extent() const { return max - min; }
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  bool empty() const { return triangles.empty(); }
  AxisAlignedBox bounds() const;
  // Area-weighted vertex normals, unit length (zero for vertices on no triangle).
  std::vector<Eigen::Vector3f> vertexNormals() const;
  // Every index in range and every coordinate finite; the message names the first offender.
  Status validate() const;
};

}  // namespace scanstation
