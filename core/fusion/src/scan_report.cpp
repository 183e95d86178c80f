#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <bit>
#include <cmath>
#include <algorithm>
#include <map>
#include <vector>
#include <numbers>

#include "scanstation/fusion/scan_processor.hpp"

namespace scanstation {

namespace {

constexpr float kSliceMm = 25;
constexpr float kCellMm = 10;     // a slice's points are joined into parts on this grid
constexpr int kGridCells = 160;   // 1.6 m across: the whole volume
constexpr int kSectors = 36;
constexpr std::size_t kMinPartPoints = 20;
constexpr double kMaxFitOffsetMm = 300;

// One horizontal slice: its points split into parts (the torso, each arm, each leg), and
// for each part the share of the sectors around its centre that hold a point.
double sliceCoverage(const std::vector<Eigen::Vector2f>& points) {
  std::vector<int> cellOf(points.size());
  std::vector<std::int32_t> label(kGridCells * kGridCells, -1);  // -1 empty, -2 occupied, else part
  auto cell = [](const Eigen::Vector2f& p) {
    const int x = std::clamp(int(p.x() / kCellMm) + kGridCells / 2, 0, kGridCells - 1);
    const int y = std::clamp(int(p.y() / kCellMm) + kGridCells / 2, 0, kGridCells - 1);
    return y * kGridCells + x;
  };
  for (std::size_t i = 0; i < points.size(); ++i) label[std::size_t(cellOf[i] = cell(points[i]))] = -2;
  int parts = 0;
  std::vector<int> stack;
  for (int start = 0; start < kGridCells * kGridCells; ++start) {
    if (label[std::size_t(start)] != -2) continue;
    label[std::size_t(start)] = parts;
    stack.push_back(start);
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = c % kGridCells + dx, y = c / kGridCells + dy;
          if (x < 0 || y < 0 || x >= kGridCells || y >= kGridCells || label[std::size_t(y * kGridCells + x)] != -2) continue;
          label[std::size_t(y * kGridCells + x)] = parts;
          stack.push_back(y * kGridCells + x);
        }
    }
    ++parts;
  }
  // Each part's centre is that of the circle fitted to its points (Kasa's least squares:
  // x^2 + y^2 + D x + E y + F = 0): unlike the centroid it stays put when only one side of
  // a limb was seen, so a half-seen limb counts as half seen.
  std::vector<Eigen::Matrix3d> normal(std::size_t(parts), Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> rhs(std::size_t(parts), Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector2d> mean(std::size_t(parts), Eigen::Vector2d::Zero());
  std::vector<std::size_t> count(std::size_t(parts), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto part = std::size_t(label[std::size_t(cellOf[i])]);
    const Eigen::Vector2d p = points[i].cast<double>();
    const Eigen::Vector3d row(p.x(), p.y(), 1.0);
    normal[part] += row * row.transpose();
    rhs[part] -= row * p.squaredNorm();
    mean[part] += p;
    ++count[part];
  }
  std::vector<Eigen::Vector2f> centre(static_cast<std::size_t>(parts));
  for (std::size_t part = 0; part < std::size_t(parts); ++part) {
    const Eigen::Vector3d def = normal[part].ldlt().solve(rhs[part]);
    const Eigen::Vector2d fitted(-def.x() / 2, -def.y() / 2);
    const Eigen::Vector2d centroid = mean[part] / double(std::max<std::size_t>(1, count[part]));
    // A straight run of points fits a circle far away: keep the centroid then.
    centre[part] = (fitted.allFinite() && (fitted - centroid).norm() < kMaxFitOffsetMm ? fitted : centroid).cast<float>();
  }
  std::vector<std::uint64_t> sectors(std::size_t(parts), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto part = std::size_t(label[std::size_t(cellOf[i])]);
    const Eigen::Vector2f d = points[i] - centre[part];
    const double angle = std::atan2(d.y(), d.x()) + std::numbers::pi;
    sectors[part] |= std::uint64_t(1) << std::min(kSectors - 1, int(angle / (2 * std::numbers::pi) * kSectors));
  }
  double covered = 0, weight = 0;
  for (std::size_t part = 0; part < std::size_t(parts); ++part) {
    if (count[part] < kMinPartPoints) continue;
    covered += double(count[part]) * std::popcount(sectors[part]) / kSectors;
    weight += double(count[part]);
  }
  return weight > 0 ? covered / weight : 0.0;
}

}  // namespace

double surfaceSeenFraction(const PointCloud& cloud) {
  std::map<int, std::vector<Eigen::Vector2f>> slices;
  for (const auto& p : cloud.points)
    slices[int(std::floor(p.position.y() / kSliceMm))].emplace_back(p.position.x(), p.position.z());
  if (slices.empty()) return 0;
  double sum = 0;
  for (const auto& [level, points] : slices) sum += sliceCoverage(points);
  return sum / double(slices.size());
}

std::string scanReportToJson(const ScanReport& report) {
  using nlohmann::json;
  json heads = json::array();
  for (const auto& h : report.heads) {
    heads.push_back({{"id", h.headId},
                     {"status", h.status},
                     {"decoded_points", h.decoded},
                     {"removed",
                      {{"floor", h.cleaning.floor},
                       {"outside_volume", h.cleaning.outsideVolume},
                       {"flying", h.cleaning.flying},
                       {"grazing", h.cleaning.grazing}}},
                     {"kept_points", h.cleaning.kept}});
  }
  json missing = json::array(), degraded = json::array();
  for (const auto& h : report.heads) {
    if (h.status == "missing") missing.push_back(h.headId);
    else if (h.status != "ok") degraded.push_back(h.headId);
  }
  const auto& n = report.floor.plane.normal;
  const json root = {
      {"format", "scanstation-scan-report"},
      {"version", 1},
      {"rig", report.rig},
      {"heads", heads},
      {"heads_missing", missing},
      {"heads_degraded", degraded},
      {"floor", {{"normal", {n.x(), n.y(), n.z()}}, {"offset_mm", report.floor.plane.offset}, {"support_points", report.floor.support}}},
      {"fused_points", report.fusedPoints},
      {"surface_seen_fraction", report.surfaceSeen},
      {"times_ms",
       {{"decode", report.times.decodeMs},
        {"triangulate", report.times.triangulateMs},
        {"floor", report.times.floorMs},
        {"clean", report.times.cleanMs},
        {"fuse", report.times.fuseMs},
        {"total", report.times.totalMs}}}};
  return root.dump(1) + "\n";
}

}  // namespace scanstation
