#include <cstdio>

#include "commands.hpp"
#include "scanstation/fusion/scan_processor.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/pipeline/capture.hpp"
#include "scanstation/pipeline/processed_scan.hpp"

namespace scanstation::cli {

int runProcess(const ProcessArguments& args) {
  auto recording = Recording::open(args.recording);
  if (!recording) return reportError("process", recording.error().message);
  auto captures = loadCaptures(*recording);
  if (!captures) return reportError("process", captures.error().message);
  ScanProcessor processor(recording->manifest().rig);
  auto scan = processor.process(*captures);
  if (!scan) return reportError("process", args.recording.string() + ": " + scan.error().message);

  if (auto ok = writeProcessedScan(*scan, args.out); !ok) return reportError("process", ok.error().message);

  const ScanReport& r = scan->report;
  std::printf("wrote %s: %zu points, surface seen %.1f %%, %.0f ms (decode %.0f, triangulate %.0f, floor %.0f, clean %.0f, fuse %.0f)\n",
              args.out.c_str(), r.fusedPoints, 100 * r.surfaceSeen, r.times.totalMs, r.times.decodeMs, r.times.triangulateMs,
              r.times.floorMs, r.times.cleanMs, r.times.fuseMs);
  for (const auto& h : r.heads)
    if (h.status != "ok") std::printf("  head %s: %s\n", h.headId.c_str(), h.status.c_str());
  return 0;
}

}  // namespace scanstation::cli
