#include "scanstation/scan/triangulate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace scanstation {
namespace {

// Rows of the projector column table: the column's undistorted coordinate changes slowly
// down the image, so a coarse step loses nothing measurable.
constexpr float kTableRowStepPx = 4;

}  // namespace

HeadTriangulator::HeadTriangulator(const Head& head, TriangulateOptions options)
    : headId_(head.id),
      options_(options),
      camera_(head.camera.model),
      projector_(head.projector.model),
      worldFromCamera_(head.worldFromCamera.rotation.cast<float>()),
      cameraCentre_(head.worldFromCamera.translation.cast<float>()),
      projectorFromCamera_(head.projector.cameraFromProjector.rotation.transpose().cast<float>()),
      cameraInProjector_(head.projector.cameraFromProjector.applyInverse(Eigen::Vector3d::Zero()).cast<float>()) {
  rays_.resize(std::size_t(camera_.width) * camera_.height);
  for (int y = 0; y < camera_.height; ++y)
    for (int x = 0; x < camera_.width; ++x)
      rays_[std::size_t(y) * camera_.width + x] = camera_.rayDirection({double(x), double(y)}).cast<float>();

  tableColumns_ = projector_.width;
  tableRowStep_ = kTableRowStepPx;
  tableRows_ = int(std::ceil(float(projector_.height - 1) / tableRowStep_)) + 1;
  columnTable_.resize(std::size_t(tableColumns_) * tableRows_);
  for (int r = 0; r < tableRows_; ++r)
    for (int u = 0; u < tableColumns_; ++u) {
      const Eigen::Vector2d distorted((u - projector_.cx) / projector_.fx, (double(r) * tableRowStep_ - projector_.cy) / projector_.fy);
      columnTable_[std::size_t(r) * tableColumns_ + u] = float(projector_.undistortNormalized(distorted).x());
    }
}

float HeadTriangulator::columnNormalised(float u, float v) const {
  // The projector's image reaches half a pixel beyond its outermost pixel centres (columns
  // -0.5 .. width - 0.5, as decoded): there the table is extrapolated linearly, not clamped.
  const float uc = std::clamp(u, -0.5f, float(projector_.width) - 0.5f);
  const float vc = std::clamp(v, -0.5f, float(projector_.height) - 0.5f) / tableRowStep_;
  const int u0 = std::clamp(int(std::floor(uc)), 0, tableColumns_ - 2);
  const int v0 = std::clamp(int(std::floor(vc)), 0, tableRows_ - 2);
  const float fu = uc - float(u0), fv = vc - float(v0);
  const float* row0 = &columnTable_[std::size_t(v0) * tableColumns_ + u0];
  const float* row1 = row0 + tableColumns_;
  return (1 - fv) * ((1 - fu) * row0[0] + fu * row0[1]) + fv * ((1 - fu) * row1[0] + fu * row1[1]);
}

OrganisedCloud HeadTriangulator::triangulate(const ProjectorCodes& codes) const {
  OrganisedCloud cloud;
  triangulateInto(codes, cloud);
  return cloud;
}

void HeadTriangulator::triangulateInto(const ProjectorCodes& codes, OrganisedCloud& cloud) const {
  cloud.valid = 0;
  cloud.headId = headId_;
  cloud.width = codes.width;
  cloud.height = codes.height;
  const std::size_t n = std::size_t(codes.width) * codes.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(n, Eigen::Vector3f(nan, nan, nan));
  cloud.confidence.assign(n, 0.f);
  cloud.viewpoint = cameraCentre_;
  if (codes.width != camera_.width || codes.height != camera_.height) return;

  const float minSine = std::sin(options_.minAngleDeg * float(std::numbers::pi) / 180);
  const Eigen::Vector3f& o = cameraInProjector_;
  const float k1 = float(projector_.distortion[0]), k2 = float(projector_.distortion[1]);
  const float p1 = float(projector_.distortion[2]), p2 = float(projector_.distortion[3]);
  const float k3 = float(projector_.distortion[4]);
  const float fy = float(projector_.fy), cy = float(projector_.cy);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(codes.confidence[i] > 0)) continue;
    const Eigen::Vector3f d = projectorFromCamera_ * rays_[i];
    // The column is the surface x = xn(u, v) z in the projector frame, where v is the
    // projector row that lit the point. xn depends on v only weakly (through distortion):
    // one pass from the centre row finds v closely enough for the second to be exact.
    float v = cy, t = 0, xn = 0;
    bool ok = true;
    for (int pass = 0; pass < 2 && ok; ++pass) {
      xn = columnNormalised(codes.column[i], v);
      const float denominator = d.x() - xn * d.z();
      ok = std::abs(denominator) > 1e-9f;
      if (!ok) break;
      t = (xn * o.z() - o.x()) / denominator;
      const Eigen::Vector3f p = o + t * d;
      ok = p.z() > 0;
      if (!ok || pass == 1) break;
      // The projector row of p: its distorted normalised y (Brown-Conrady, as CameraModel).
      const float x = p.x() / p.z(), y = p.y() / p.z(), r2 = x * x + y * y;
      const float radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
      v = fy * (y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y) + cy;
    }
    if (!ok || t < options_.minDistanceMm || t > options_.maxDistanceMm) continue;
    const float grazing = std::abs(Eigen::Vector3f(1, 0, -xn).normalized().dot(d));
    if (grazing < minSine) continue;
    cloud.points[i] = worldFromCamera_ * (t * rays_[i]) + cameraCentre_;
    cloud.confidence[i] = codes.confidence[i];
    ++cloud.valid;
  }
}

}  // namespace scanstation
