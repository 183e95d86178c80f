#include <cstdio>

#include "commands.hpp"
#include "rig_address.hpp"
#include "scanstation/common/parallel.hpp"
#include "scanstation/io/recording.hpp"

namespace scanstation::cli {

int runCapture(const CaptureArguments& args) {
  auto clock = std::make_shared<SteadyClock>();
  auto rig = createRig(args.rig, clock);
  if (!rig) return reportError("capture", rig.error().message);
  const RigDefinition& definition = (*rig)->definition();
  auto writer = RecordingWriter::create(args.out, definition, "scanstation capture");
  if (!writer) return reportError("capture", writer.error().message);
  // Events are recorded with the frames: a field recording keeps what happened during it.
  (*rig)->setEventHandler([&](const RigEvent& event) {
    writer->addEvent({event.timestamp.count(), std::string(toString(event.kind)), event.headId, event.message});
  });
  if (auto ok = (*rig)->open(); !ok) return reportError("capture", ok.error().message);
  RigConfiguration configuration;
  configuration.frameTimeout = Microseconds(std::int64_t(args.frameTimeoutMs) * 1000);
  if (auto ok = (*rig)->configure(configuration); !ok) return reportError("capture", ok.error().message);

  std::size_t frames = 0;
  std::vector<std::string> missing;
  for (std::size_t group = 0; group < definition.schedule.size(); ++group) {
    // Frames are kept in memory while the group fires and written (PNG-encoded, on every
    // core) once it is done, so that writing never holds up the rig's pace.
    std::vector<Frame> captured;
    auto report = (*rig)->capture(group, [&](Frame&& frame) -> Status {
      captured.push_back(std::move(frame));
      return {};
    });
    if (!report) return reportError("capture", "group " + std::to_string(group) + ": " + report.error().message);
    auto written = parallelFor(captured.size(), 0, [&](std::size_t i) {
      const Frame& frame = captured[i];
      return writer->addFrame({frame.headId, frame.index, frame.exposureUs, frame.timestamp.count()}, frame.image);
    });
    if (!written) return reportError("capture", written.error().message);
    frames += report->frames;
    missing.insert(missing.end(), report->headsMissing.begin(), report->headsMissing.end());
  }
  (*rig)->close();
  if (auto ok = writer->finish(); !ok) return reportError("capture", ok.error().message);
  std::printf("wrote %s: %zu frames from %zu heads of rig %s", args.out.c_str(), frames,
              definition.heads.size() - missing.size(), definition.name.c_str());
  if (!missing.empty()) {
    std::printf("; no frames from");
    for (const auto& id : missing) std::printf(" %s", id.c_str());
  }
  std::printf("\n");
  return 0;
}

}  // namespace scanstation::cli
