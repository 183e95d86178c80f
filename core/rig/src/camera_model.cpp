#include "scanstation/rig/camera_model.hpp"

namespace scanstation {

std::optional<Pose> Pose::lookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                 const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = target - position;
  if (forward.norm() < 1e-9) return std::nullopt;
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d xRaw = z.cross(up);
  if (xRaw.norm() < 1e-9) return std::nullopt;  // looking straight along `up`: no roll defined
  const Eigen::Vector3d x = xRaw.normalized();
  const Eigen::Vector3d y = z.cross(x);
  Pose pose;
  pose.rotation.col(0) = x;
  pose.rotation.col(1) = y;
  pose.rotation.col(2) = z;
  pose.translation = position;
  return pose;
}

Eigen::Vector2d CameraModel::distortNormalized(const Eigen::Vector2d& p) const {
  const auto [k1, k2, p1, p2, k3] = distortion;
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d CameraModel::undistortNormalized(const Eigen::Vector2d& distorted) const {
  // Fixed-point iteration, as OpenCV's undistortPoints does; converges in a few steps for
  // the mild distortion of machine-vision lenses.
  Eigen::Vector2d p = distorted;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d error = distortNormalized(p) - distorted;
    p -= error;
    if (error.squaredNorm() < 1e-20) break;
  }
  return p;
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& local) const {
  if (local.z() <= 1e-9) return std::nullopt;
  const Eigen::Vector2d d = distortNormalized({local.x() / local.z(), local.y() / local.z()});
  return Eigen::Vector2d(fx * d.x() + cx, fy * d.y() + cy);
}

Eigen::Vector3d CameraModel::rayDirection(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d n = undistortNormalized({(pixel.x() - cx) / fx, (pixel.y() - cy) / fy});
  return Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
}

}  // namespace scanstation
