#include <chrono>
#include <cstdio>

#include "commands.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/io/sha256.hpp"
#include "scanstation/rig/rig_toml.hpp"
#include "scanstation/simulators/scan_synthesiser.hpp"

namespace scanstation::cli {
namespace {

// The platform reaches a little past the scan volume, as a booth's floor does.
constexpr float kPlatformMarginMm = 100;

}  // namespace

int runSynth(const SynthArguments& args) {
  const auto start = std::chrono::steady_clock::now();
  auto rig = loadRigToml(args.rig);
  if (!rig) return reportError("synth", rig.error().message);
  auto meshBytes = readFile(args.body);
  if (!meshBytes) return reportError("synth", meshBytes.error().message);
  auto body = parseObj(*meshBytes, args.body.string());
  if (!body) return reportError("synth", body.error().message);
  auto scene = SynthScene::create(*body, float(rig->volume.radiusMm) + kPlatformMarginMm);
  if (!scene) return reportError("synth", scene.error().context(args.body.string()).message);

  SynthOptions options;
  options.seed = args.seed;
  if (args.noise) options.readNoise = *args.noise;
  options.droppedHeads.insert(args.dropHeads.begin(), args.dropHeads.end());
  options.darkBand = args.darkBand;
  options.threads = args.threads;

  auto writer = RecordingWriter::create(args.out, *rig, "scanstation synth");
  if (!writer) return reportError("synth", writer.error().message);
  writer->setGroundTruth({args.body.filename().string(), sha256Hex(std::as_bytes(std::span(*meshBytes)))});
  auto report = ScanSynthesiser(*scene, options).render(*rig, *writer);
  if (!report) return reportError("synth", report.error().message);
  if (auto ok = writer->finish(); !ok) return reportError("synth", ok.error().message);

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s: %zu heads, %zu frames of rig %s (%.2f s capture) in %.2f s\n", args.out.c_str(),
              report->heads.size(), report->frames, rig->name.c_str(), rig->captureDurationSeconds(), seconds);
  for (const auto& head : report->heads) {
    std::printf("  %-12s body %7zu px (%5.1f %% lit)  platform %7zu px\n", head.headId.c_str(), head.bodyPixels,
                head.bodyPixels ? 100.0 * double(head.litBodyPixels) / double(head.bodyPixels) : 0.0, head.platformPixels);
  }
  return 0;
}

}  // namespace scanstation::cli
