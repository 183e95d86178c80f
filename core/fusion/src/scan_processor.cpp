#include "scanstation/fusion/scan_processor.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include "scanstation/common/parallel.hpp"

namespace scanstation {
namespace {

// A head with fewer points than this share of the median head is reported degraded.
constexpr double kDegradedShare = 0.2;
// About a third of a head's pixels see the body: what the working buffers are sized for.
constexpr std::size_t kExpectedSurfelShare = 3;

class Stopwatch {
 public:
  double lapMs() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

ScanProcessor::ScanProcessor(const RigDefinition& rig, ProcessingOptions options)
    : rig_(rig),
      options_(options),
      codes_(rig.heads.size()),
      clouds_(rig.heads.size()),
      surfels_(rig.heads.size()),
      fusion_([&] {
        FusionOptions fusion = options.fusion;
        if (fusion.threads == 0) fusion.threads = options.threads;
        return fusion;
      }()) {
  std::vector<std::optional<HeadTriangulator>> built(rig_.heads.size());
  (void)parallelFor(rig_.heads.size(), options_.threads, [&](std::size_t h) -> Status {
    built[h].emplace(rig_.heads[h], options_.triangulate);
    return {};
  });
  for (auto& t : built) triangulators_.push_back(std::move(*t));
  prepareBuffers();
}

void ScanProcessor::prepareBuffers() {
  // Touch every working buffer once now, at start-up, so that no scan pays for fresh pages.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::size_t surfels = 0;
  (void)parallelFor(rig_.heads.size(), options_.threads, [&](std::size_t h) -> Status {
    const auto& camera = rig_.heads[h].camera.model;
    const std::size_t n = std::size_t(camera.width) * camera.height;
    codes_[h].column.assign(n, nan);
    codes_[h].confidence.assign(n, 0.f);
    clouds_[h].points.assign(n, Eigen::Vector3f(nan, nan, nan));
    clouds_[h].confidence.assign(n, 0.f);
    surfels_[h].resize(n / kExpectedSurfelShare);
    surfels_[h].clear();
    return {};
  });
  for (const Head& head : rig_.heads) surfels += std::size_t(head.camera.model.width) * head.camera.model.height / kExpectedSurfelShare;
  fusion_.prepare(surfels);
}

Result<ProcessedScan> ScanProcessor::process(std::span<const HeadCapture> captures) {
  Stopwatch total, stage;
  ProcessedScan scan;
  ScanReport& report = scan.report;
  report.rig = rig_.name;

  // Which capture belongs to which head of the rig.
  std::vector<const HeadCapture*> byHead(rig_.heads.size(), nullptr);
  for (const auto& capture : captures) {
    const auto it = std::ranges::find(rig_.heads, capture.headId, &Head::id);
    if (it == rig_.heads.end()) return fail(ErrorCode::InvalidInput, "frames from head '" + capture.headId + "', which rig " + rig_.name + " does not have");
    const std::size_t h = std::size_t(it - rig_.heads.begin());
    if (byHead[h] != nullptr) return fail(ErrorCode::InvalidInput, "two sets of frames from head " + capture.headId);
    byHead[h] = &capture;
  }
  if (std::ranges::all_of(byHead, [](auto* c) { return c == nullptr; }))
    return fail(ErrorCode::InvalidInput, "no head delivered frames: nothing to process");

  const std::size_t headCount = rig_.heads.size();
  auto decoded = parallelFor(headCount, options_.threads, [&](std::size_t h) -> Status {
    if (byHead[h] == nullptr) return {};
    return decodeHeadInto(rig_, rig_.heads[h], byHead[h]->frames, options_.decode, codes_[h]);
  });
  if (!decoded) return fail(decoded.error());
  report.times.decodeMs = stage.lapMs();

  for (std::size_t h = 0; h < headCount; ++h) {
    if (byHead[h] != nullptr) continue;
    clouds_[h].points.clear();  // a head that delivered nothing this scan shows nothing of the last
    clouds_[h].confidence.clear();
    clouds_[h].valid = 0;
  }
  (void)parallelFor(headCount, options_.threads, [&](std::size_t h) -> Status {
    if (byHead[h] != nullptr) triangulators_[h].triangulateInto(codes_[h], clouds_[h]);
    return {};
  });
  report.times.triangulateMs = stage.lapMs();

  report.floor = fitFloor(clouds_);
  report.times.floorMs = stage.lapMs();

  std::vector<HeadCleaningReport> cleaning(headCount);
  (void)parallelFor(headCount, options_.threads, [&](std::size_t h) -> Status {
    surfels_[h].clear();
    if (byHead[h] == nullptr) return {};
    cleaning[h] = cleanHead(clouds_[h], std::uint8_t(h), report.floor.plane, rig_.volume,
                            float(rig_.heads[h].camera.model.fx), options_.cleaning, surfels_[h]);
    return {};
  });
  report.times.cleanMs = stage.lapMs();

  const std::vector<std::span<const Surfel>> heads(surfels_.begin(), surfels_.end());
  std::vector<std::string> headIds;
  for (const Head& head : rig_.heads) headIds.push_back(head.id);
  scan.cloud = fusion_.fuse(heads, std::move(headIds));
  report.times.fuseMs = stage.lapMs();

  std::vector<std::size_t> kept;
  for (std::size_t h = 0; h < headCount; ++h)
    if (byHead[h] != nullptr) kept.push_back(cleaning[h].kept);
  std::ranges::sort(kept);
  const double median = kept.empty() ? 0.0 : double(kept[kept.size() / 2]);
  for (std::size_t h = 0; h < headCount; ++h) {
    HeadScanReport& head = report.heads.emplace_back();
    head.headId = rig_.heads[h].id;
    head.cleaning = cleaning[h];
    head.decoded = byHead[h] != nullptr ? codes_[h].valid : 0;
    head.status = byHead[h] == nullptr        ? "missing"
                  : cleaning[h].kept == 0     ? "blind"
                  : double(cleaning[h].kept) < kDegradedShare * median ? "degraded"
                                                                        : "ok";
  }
  report.fusedPoints = scan.cloud.points.size();
  if (scan.cloud.points.empty())
    return fail(ErrorCode::InvalidInput, "no body in the booth: no head saw anything above the platform");
  report.surfaceSeen = surfaceSeenFraction(scan.cloud);
  report.times.totalMs = total.lapMs();
  return scan;
}

}  // namespace scanstation
