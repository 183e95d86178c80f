#include <cstdio>

#include "commands.hpp"
#include "scanstation/common/parallel.hpp"
#include "scanstation/fusion/scan_processor.hpp"
#include "scanstation/io/cloud_ply.hpp"
#include "scanstation/io/recording.hpp"

namespace scanstation::cli {
namespace {

Result<std::vector<HeadCapture>> loadCaptures(const Recording& recording) {
  const auto& heads = recording.manifest().heads;
  std::vector<HeadCapture> captures(heads.size());
  auto ok = parallelFor(heads.size(), 0, [&](std::size_t h) -> Status {
    captures[h].headId = heads[h].headId;
    for (std::size_t i = 0; i < heads[h].frames.size(); ++i) {
      auto frame = recording.loadFrame(heads[h], i);
      if (!frame) return fail(frame.error());
      captures[h].frames.push_back(std::move(*frame));
    }
    return {};
  });
  if (!ok) return fail(ok.error());
  return captures;
}

}  // namespace

int runProcess(const ProcessArguments& args) {
  auto recording = Recording::open(args.recording);
  if (!recording) return reportError("process", recording.error().message);
  auto captures = loadCaptures(*recording);
  if (!captures) return reportError("process", captures.error().message);
  ScanProcessor processor(recording->manifest().rig);
  auto scan = processor.process(*captures);
  if (!scan) return reportError("process", args.recording.string() + ": " + scan.error().message);

  auto out = StagingDirectory::create(args.out);
  if (!out) return reportError("process", out.error().message);
  if (auto ok = writeCloudPly(out->path() / "cloud.ply", scan->cloud); !ok) return reportError("process", ok.error().message);
  if (auto ok = writeFileAtomically(out->path() / "report.json", scanReportToJson(scan->report)); !ok)
    return reportError("process", ok.error().message);
  if (auto ok = out->commit(); !ok) return reportError("process", ok.error().message);

  const ScanReport& r = scan->report;
  std::printf("wrote %s: %zu points, surface seen %.1f %%, %.0f ms (decode %.0f, triangulate %.0f, floor %.0f, clean %.0f, fuse %.0f)\n",
              args.out.c_str(), r.fusedPoints, 100 * r.surfaceSeen, r.times.totalMs, r.times.decodeMs, r.times.triangulateMs,
              r.times.floorMs, r.times.cleanMs, r.times.fuseMs);
  for (const auto& h : r.heads)
    if (h.status != "ok") std::printf("  head %s: %s\n", h.headId.c_str(), h.status.c_str());
  return 0;
}

}  // namespace scanstation::cli
