#pragma once
// From the frames of every head to one clean, fused body cloud with normals, and a report.
// Stages, each timed: decode (per head) -> triangulate (per head) -> fit the floor ->
// clean (per head) -> fuse. Heads run in parallel within a stage. A missing or blind head
// degrades the scan, and the report says so; a scan in which no head saw a body fails.

#include <span>
#include <string>
#include <vector>

#include "scanstation/fusion/clean_head.hpp"
#include "scanstation/fusion/floor.hpp"
#include "scanstation/fusion/voxel_fusion.hpp"
#include "scanstation/mesh/point_cloud.hpp"
#include "scanstation/scan/decode.hpp"
#include "scanstation/scan/triangulate.hpp"

namespace scanstation {

struct HeadCapture {
  std::string headId;
  std::vector<GrayImage> frames;  // in the rig's pattern order
};

struct ProcessingOptions {
  DecodeOptions decode;
  TriangulateOptions triangulate;
  CleaningOptions cleaning;
  FusionOptions fusion;
  unsigned threads = 0;  // 0: one per core
};

struct HeadScanReport {
  std::string headId;
  std::string status;  // "ok", "missing" (no frames), "blind" (nothing usable), "degraded" (far fewer points than the others)
  std::size_t decoded = 0;
  HeadCleaningReport cleaning;
};

struct StageTimes {
  double decodeMs = 0, triangulateMs = 0, floorMs = 0, cleanMs = 0, fuseMs = 0, totalMs = 0;
};

struct ScanReport {
  std::string rig;
  std::vector<HeadScanReport> heads;
  FloorFit floor;
  std::size_t fusedPoints = 0;
  // How much of the body's surface was seen, as the scan itself can tell: in 25 mm slices,
  // each part of the body (torso, arm, leg: points joined on a 10 mm grid) is looked at from
  // its centre, and the share of 10-degree sectors holding points is averaged, weighted by
  // points, then over the slices. 1 when every part was seen all the way round.
  double surfaceSeen = 0;
  StageTimes times;
};

struct ProcessedScan {
  PointCloud cloud;
  ScanReport report;
};

// Built once per rig (each head's triangulator and its ray tables), then processes scan after
// scan in the same working buffers: on this class of machine touching fresh memory costs
// more than the processing, so a station's second scan is its fast one. One scan at a time.
class ScanProcessor {
 public:
  explicit ScanProcessor(const RigDefinition& rig, ProcessingOptions options = {});
  Result<ProcessedScan> process(std::span<const HeadCapture> captures);
  const RigDefinition& rig() const { return rig_; }

 private:
  void prepareBuffers();

  RigDefinition rig_;
  ProcessingOptions options_;
  std::vector<HeadTriangulator> triangulators_;  // by rig head index
  // Working buffers, by rig head index, kept between scans.
  std::vector<ProjectorCodes> codes_;
  std::vector<OrganisedCloud> clouds_;
  std::vector<std::vector<Surfel>> surfels_;
  VoxelFusion fusion_;
};

std::string scanReportToJson(const ScanReport& report);
double surfaceSeenFraction(const PointCloud& cloud);

}  // namespace scanstation
