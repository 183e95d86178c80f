#include <cstdio>

#include "commands.hpp"
#include "scanstation/pipeline/capture.hpp"
#include "scanstation/pipeline/rig_address.hpp"

namespace scanstation::cli {

int runCapture(const CaptureArguments& args) {
  auto rig = createRig(args.rig, std::make_shared<SteadyClock>());
  if (!rig) return reportError("capture", rig.error().message);
  CaptureOptions options;
  options.frameTimeout = Microseconds(std::int64_t(args.frameTimeoutMs) * 1000);
  options.createdBy = "scanstation capture";
  auto summary = captureRecording(**rig, args.out, options);
  if (!summary) return reportError("capture", summary.error().message);
  std::printf("wrote %s: %zu frames from %zu heads of rig %s", args.out.c_str(), summary->frames, summary->headsCaptured,
              (*rig)->definition().name.c_str());
  if (!summary->headsMissing.empty()) {
    std::printf("; no frames from");
    for (const auto& id : summary->headsMissing) std::printf(" %s", id.c_str());
  }
  std::printf("\n");
  return 0;
}

}  // namespace scanstation::cli
