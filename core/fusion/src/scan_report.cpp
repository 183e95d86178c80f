#include <nlohmann/json.hpp>

#include <bit>
#include <cmath>
#include <map>
#include <numbers>

#include "scanstation/fusion/scan_processor.hpp"

namespace scanstation {

double surfaceSeenFraction(const PointCloud& cloud) {
  constexpr float kSliceMm = 25;
  constexpr int kSectors = 72;
  struct Slice {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    std::size_t count = 0;
    std::uint64_t sectors[2] = {0, 0};
  };
  std::map<int, Slice> slices;
  for (const auto& p : cloud.points) {
    Slice& s = slices[int(std::floor(p.position.y() / kSliceMm))];
    s.sum += Eigen::Vector2d(p.position.x(), p.position.z());
    ++s.count;
  }
  for (const auto& p : cloud.points) {
    Slice& s = slices[int(std::floor(p.position.y() / kSliceMm))];
    const Eigen::Vector2d centre = s.sum / double(s.count);
    const double angle = std::atan2(p.position.z() - centre.y(), p.position.x() - centre.x()) + std::numbers::pi;
    const int sector = std::min(kSectors - 1, int(angle / (2 * std::numbers::pi) * kSectors));
    s.sectors[sector / 64] |= std::uint64_t(1) << (sector % 64);
  }
  if (slices.empty()) return 0;
  double sum = 0;
  for (const auto& [level, s] : slices) sum += double(std::popcount(s.sectors[0]) + std::popcount(s.sectors[1])) / kSectors;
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
