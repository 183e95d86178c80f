#include <cstdio>

#include "commands.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation::cli {
namespace {

// A pixel counts as covered when the projector's white lifts it this far above black:
// well above the camera noise, so that only pixels a decoder can use are counted.
constexpr int kCoverageContrast = 20;

void printRig(const RigDefinition& rig) {
  std::printf("rig %s: %zu heads, %zu capture groups, %d frames per head (Gray %d bits + inverses, %d-step phase, "
              "period %.0f px)\n",
              rig.name.c_str(), rig.heads.size(), rig.schedule.size(), rig.patterns.frameCount(), rig.patterns.grayBits,
              rig.patterns.phaseSteps, rig.patterns.phasePeriodPx);
  std::printf("capture duration %.3f s (the customer stands still this long)\n", rig.captureDurationSeconds());
  for (std::size_t g = 0; g < rig.schedule.size(); ++g) {
    std::printf("  group %zu (%.3f s):", g, rig.groupDurationSeconds(g));
    for (const auto& id : rig.schedule[g]) std::printf(" %s", id.c_str());
    std::printf("\n");
  }
}

Result<double> coverage(const Recording& recording, const HeadRecording& head) {
  // Frames 0 and 1 are white and black in every pattern set.
  auto white = recording.loadFrame(head, 0);
  if (!white) return fail(white.error());
  auto black = recording.loadFrame(head, 1);
  if (!black) return fail(black.error());
  std::size_t covered = 0;
  for (std::size_t i = 0; i < white->pixels.size(); ++i) covered += int(white->pixels[i]) - int(black->pixels[i]) > kCoverageContrast;
  return double(covered) / double(white->pixels.size());
}

int inspectRecording(const std::filesystem::path& folder) {
  auto recording = Recording::open(folder);
  if (!recording) return reportError("inspect", recording.error().message);
  if (auto ok = recording->verify(); !ok) return reportError("inspect", ok.error().message);
  const RecordingManifest& m = recording->manifest();
  std::printf("recording %s (written by %s): valid, every frame checked\n", folder.c_str(), m.createdBy.c_str());
  printRig(m.rig);
  std::printf("heads: %zu of %zu delivered frames\n", m.heads.size(), m.rig.heads.size());
  for (const Head& head : m.rig.heads) {
    const HeadRecording* recorded = m.findHead(head.id);
    if (recorded == nullptr) {
      std::printf("  %-12s %-8s no frames (dropped out)\n", head.id.c_str(), head.serial.c_str());
      continue;
    }
    auto covered = coverage(*recording, *recorded);
    if (!covered) return reportError("inspect", covered.error().message);
    std::printf("  %-12s %-8s %zu frames %dx%d, exposure %d us, coverage %5.1f %% of the image\n", head.id.c_str(),
                recorded->serial.c_str(), recorded->frames.size(), recorded->width, recorded->height,
                recorded->frames.front().exposureUs, 100 * *covered);
  }
  std::printf("events: %zu\n", m.events.size());
  for (const auto& e : m.events)
    std::printf("  %8.1f ms %s %s %s\n", double(e.timestampUs) / 1000, e.kind.c_str(), e.headId.c_str(), e.message.c_str());
  if (m.groundTruth) std::printf("ground truth: %s (sha256 %s)\n", m.groundTruth->mesh.c_str(), m.groundTruth->sha256.c_str());
  return 0;
}

}  // namespace

int runInspect(const InspectArguments& args) {
  if (args.path.extension() == ".toml") {
    auto rig = loadRigToml(args.path);
    if (!rig) return reportError("inspect", rig.error().message);
    std::printf("rig definition %s: valid\n", args.path.c_str());
    printRig(*rig);
    return 0;
  }
  return inspectRecording(args.path);
}

}  // namespace scanstation::cli
