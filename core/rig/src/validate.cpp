#include <cmath>
#include <set>
#include <string>

#include "scanstation/rig/rig_definition.hpp"

namespace scanstation {
namespace {

constexpr std::size_t kMaxHeads = 255;

Error invalid(const std::string& where, const std::string& what) {
  return Error{ErrorCode::InvalidInput, where + ": " + what};
}

std::string headPath(std::size_t index, const Head& head) {
  return "heads[" + std::to_string(index) + "] (" + (head.id.empty() ? "no id" : head.id) + ")";
}

std::optional<Error> checkModel(const CameraModel& m, const std::string& where) {
  if (m.width <= 0 || m.height <= 0 || m.width > 16384 || m.height > 16384)
    return invalid(where, "resolution " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                              " is not in 1..16384");
  if (!(m.fx > 0) || !(m.fy > 0) || !std::isfinite(m.fx) || !std::isfinite(m.fy))
    return invalid(where, "focal lengths fx, fy must be positive");
  if (!(m.cx >= 0 && m.cx <= m.width) || !(m.cy >= 0 && m.cy <= m.height))
    return invalid(where, "principal point (cx, cy) must lie inside the image");
  for (double k : m.distortion) {
    if (!std::isfinite(k) || std::abs(k) > 10) return invalid(where, "distortion coefficients must be finite and below 10");
  }
  return std::nullopt;
}

std::optional<Error> checkRotation(const Eigen::Matrix3d& r, const std::string& where) {
  if (!r.allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      std::abs(r.determinant() - 1) > 1e-6)
    return invalid(where, "rotation is not a proper rotation matrix (orthonormal, determinant 1)");
  return std::nullopt;
}

// Does the ray o + t d, t > 0, pass through the volume's cylinder?
bool rayMeetsVolume(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const ScanVolume& volume) {
  double tNear = 0, tFar = std::numeric_limits<double>::infinity();
  const double a = d.x() * d.x() + d.z() * d.z();
  const double b = 2 * (o.x() * d.x() + o.z() * d.z());
  const double c = o.x() * o.x() + o.z() * o.z() - volume.radiusMm * volume.radiusMm;
  if (a < 1e-12) {
    if (c > 0) return false;  // vertical ray outside the cylinder
  } else {
    const double disc = b * b - 4 * a * c;
    if (disc < 0) return false;
    const double s = std::sqrt(disc);
    tNear = std::max(tNear, (-b - s) / (2 * a));
    tFar = std::min(tFar, (-b + s) / (2 * a));
  }
  if (std::abs(d.y()) < 1e-12) {
    if (o.y() < 0 || o.y() > volume.heightMm) return false;
  } else {
    double t0 = (0 - o.y()) / d.y(), t1 = (volume.heightMm - o.y()) / d.y();
    if (t0 > t1) std::swap(t0, t1);
    tNear = std::max(tNear, t0);
    tFar = std::min(tFar, t1);
  }
  return tNear < tFar;
}

std::optional<Error> checkHead(std::size_t index, const Head& head, const RigDefinition& rig) {
  const std::string where = headPath(index, head);
  if (auto e = checkModel(head.camera.model, where + ".camera")) return e;
  if (auto e = checkModel(head.projector.model, where + ".projector")) return e;
  if (!(head.camera.fps > 0 && head.camera.fps <= 1000))
    return invalid(where + ".camera.fps", "must be in (0, 1000]");
  if (head.camera.exposureUs <= 0 || head.camera.exposureUs > 1e6 / head.camera.fps)
    return invalid(where + ".camera.exposure_us", "must be positive and fit in one frame period (" +
                                                       std::to_string(int(1e6 / head.camera.fps)) + " us)");
  if (auto e = checkRotation(head.worldFromCamera.rotation, where + ".rotation")) return e;
  if (auto e = checkRotation(head.projector.cameraFromProjector.rotation, where + ".projector.rotation")) return e;

  const Eigen::Vector3d& c = head.worldFromCamera.translation;
  if (std::hypot(c.x(), c.z()) <= rig.volume.radiusMm && c.y() >= 0 && c.y() <= rig.volume.heightMm)
    return invalid(where + ".position_mm", "the camera stands inside the scan volume");
  if (!rayMeetsVolume(c, head.worldFromCamera.rotation.col(2), rig.volume))
    return invalid(where, "the camera cannot see the scan volume (its optical axis misses it)");
  const Pose projector = head.worldFromProjector();
  if (!rayMeetsVolume(projector.translation, projector.rotation.col(2), rig.volume))
    return invalid(where + ".projector", "the projector cannot light the scan volume (its optical axis misses it)");

  const double stripePx = double(head.projector.model.width) / (1 << rig.patterns.grayBits);
  if (stripePx < 1)
    return invalid("patterns.gray_bits", std::to_string(rig.patterns.grayBits) + " bits make stripes narrower than a pixel on " +
                                             where + "'s " + std::to_string(head.projector.model.width) + "-pixel projector");
  if (stripePx > rig.patterns.phasePeriodPx)
    return invalid("patterns.phase_period_px", "the Gray code stripes of " + where + " (" + std::to_string(stripePx) +
                                                   " px) are wider than the phase period, so phase cannot be unwrapped");
  return std::nullopt;
}

std::optional<Error> checkSchedule(const RigDefinition& rig) {
  if (rig.schedule.empty()) return invalid("capture.schedule", "no capture groups");
  std::set<std::string> scheduled;
  for (std::size_t g = 0; g < rig.schedule.size(); ++g) {
    const std::string where = "capture.schedule[" + std::to_string(g) + "]";
    if (rig.schedule[g].empty()) return invalid(where, "empty group");
    for (const auto& id : rig.schedule[g]) {
      if (rig.findHead(id) == nullptr) return invalid(where, "unknown head '" + id + "'");
      if (!scheduled.insert(id).second) return invalid(where, "head '" + id + "' is scheduled twice");
    }
  }
  for (const auto& head : rig.heads) {
    if (!scheduled.contains(head.id)) return invalid("capture.schedule", "head '" + head.id + "' is in no group");
  }
  return std::nullopt;
}

}  // namespace

Status validate(const RigDefinition& rig) {
  if (rig.name.empty()) return fail(invalid("name", "missing"));
  if (!(rig.volume.radiusMm > 0) || !(rig.volume.heightMm > 0))
    return fail(invalid("volume", "radius_mm and height_mm must be positive"));
  const PatternSet& p = rig.patterns;
  if (p.grayBits < 1 || p.grayBits > 16) return fail(invalid("patterns.gray_bits", "must be in 1..16"));
  if (p.phaseSteps < 3 || p.phaseSteps > 16) return fail(invalid("patterns.phase_steps", "must be in 3..16"));
  if (!(p.phasePeriodPx >= 3)) return fail(invalid("patterns.phase_period_px", "must be at least 3"));
  if (rig.heads.empty()) return fail(invalid("heads", "the rig has no heads"));
  // A cloud point names the head that saw it in one byte.
  if (rig.heads.size() > kMaxHeads)
    return fail(invalid("heads", std::to_string(rig.heads.size()) + " heads; a rig has at most " + std::to_string(kMaxHeads)));

  std::set<std::string> ids, serials;
  for (std::size_t i = 0; i < rig.heads.size(); ++i) {
    const Head& head = rig.heads[i];
    const std::string where = headPath(i, head);
    if (head.id.empty()) return fail(invalid(where + ".id", "missing"));
    if (head.id.find_first_of("/\\ \t\n") != std::string::npos)
      return fail(invalid(where + ".id", "must not contain slashes or white space (it names a folder)"));
    if (!ids.insert(head.id).second) return fail(invalid(where + ".id", "duplicate head id '" + head.id + "'"));
    if (!head.serial.empty() && !serials.insert(head.serial).second)
      return fail(invalid(where + ".serial", "duplicate serial '" + head.serial + "'"));
    if (auto e = checkHead(i, head, rig)) return fail(*e);
  }
  if (auto e = checkSchedule(rig)) return fail(*e);
  return {};
}

}  // namespace scanstation
