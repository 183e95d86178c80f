#pragma once
// The fused body cloud: what core/fusion produces and core/body consumes, written as PLY.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace scanstation {

struct CloudPoint {
  Eigen::Vector3f position{0, 0, 0};  // mm, world frame
  Eigen::Vector3f normal{0, 0, 0};    // unit, pointing out of the body
  float confidence = 0;               // in [0, 1]: how much the decoder trusted it
  std::uint8_t head = 0;              // index into PointCloud::heads: the head that saw it best
};

struct PointCloud {
  std::vector<CloudPoint> points;
  std::vector<std::string> heads;  // head ids, by index
};

}  // namespace scanstation
