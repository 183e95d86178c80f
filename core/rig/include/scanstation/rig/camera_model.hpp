#pragma once
// Pinhole camera with OpenCV's Brown-Conrady distortion (k1, k2, p1, p2, k3), used for both
// the cameras and the projectors of a head (a projector is a camera run backwards).
// Local frame as in OpenCV: +x right, +y down, +z forward along the optical axis.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>

namespace scanstation {

// A rigid transform that maps local coordinates into its parent frame: p_parent = R p_local + t.
struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& local) const { return rotation * local + translation; }
  Eigen::Vector3d applyInverse(const Eigen::Vector3d& parent) const {
    return rotation.transpose() * (parent - translation);
  }
  Pose operator*(const Pose& inner) const {
    return Pose{rotation * inner.rotation, rotation * inner.translation + translation};
  }
  // A pose at `position` whose +z looks at `target`, with +y pointing as far down (-up) as it can.
  static std::optional<Pose> lookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                    const Eigen::Vector3d& up);
};

struct CameraModel {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> distortion{};  // k1, k2, p1, p2, k3

  // Pixel coordinates (pixel centres at integers) of a point in the local frame;
  // nullopt for points at or behind the optical centre.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& local) const;
  // Unit direction, in the local frame, of the ray through a pixel position.
  Eigen::Vector3d rayDirection(const Eigen::Vector2d& pixel) const;
  bool contains(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width - 0.5 && pixel.y() < height - 0.5;
  }

  Eigen::Vector2d distortNormalized(const Eigen::Vector2d& undistorted) const;
  Eigen::Vector2d undistortNormalized(const Eigen::Vector2d& distorted) const;
};

}  // namespace scanstation
