#pragma once
// Triangulation: each decoded camera pixel's ray (lens distortion undone) against the surface
// of its projector column (the projector's distortion included), in the world frame.
// The result stays organised, one point per pixel, so that neighbours come for free.
//
// A HeadTriangulator is built once per head (when the rig's calibration is loaded) and
// triangulates every scan: it holds the camera's ray for every pixel and a table of the
// projector's undistorted column coordinate over its image, so that a scan costs a few dozen
// flops per pixel.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "scanstation/rig/rig_definition.hpp"
#include "scanstation/scan/decode.hpp"

namespace scanstation {

struct OrganisedCloud {
  std::string headId;
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;  // world frame, mm; NaN where invalid
  std::vector<float> confidence;        // 0 where invalid
  Eigen::Vector3f viewpoint{0, 0, 0};   // the camera's centre: normals face it
  std::size_t valid = 0;

  bool isValid(std::size_t i) const { return confidence[i] > 0; }
};

struct TriangulateOptions {
  float minDistanceMm = 200;  // nearer than this to the camera is no body
  float maxDistanceMm = 4000;
  float minAngleDeg = 2;      // camera ray vs projector column surface: below it depth is unstable
};

class HeadTriangulator {
 public:
  explicit HeadTriangulator(const Head& head, TriangulateOptions options = {});
  OrganisedCloud triangulate(const ProjectorCodes& codes) const;
  // The same into `out`, reusing its memory.
  void triangulateInto(const ProjectorCodes& codes, OrganisedCloud& out) const;
  const std::string& headId() const { return headId_; }

 private:
  // Undistorted normalised x of projector pixel (u, v), bilinear in a table.
  float columnNormalised(float u, float v) const;

  std::string headId_;
  TriangulateOptions options_;
  CameraModel camera_;
  CameraModel projector_;
  Eigen::Matrix3f worldFromCamera_;
  Eigen::Vector3f cameraCentre_;
  Eigen::Matrix3f projectorFromCamera_;
  Eigen::Vector3f cameraInProjector_;
  std::vector<Eigen::Vector3f> rays_;  // per camera pixel, camera frame, unit
  int tableColumns_ = 0, tableRows_ = 0;
  float tableRowStep_ = 1;
  std::vector<float> columnTable_;
};

}  // namespace scanstation
