#include "scanstation/pipeline/capture.hpp"

#include "scanstation/common/parallel.hpp"
#include "scanstation/drivers/recording/recording_frames.hpp"

namespace scanstation {

namespace {

// Opens and configures the rig and fires every group into `writer`; the caller closes the rig.
Result<CaptureSummary> captureGroups(Rig& rig, RecordingWriter& writer, const CaptureOptions& options) {
  if (auto ok = rig.open(); !ok) return fail(ok.error());
  RigConfiguration configuration;
  configuration.frameTimeout = options.frameTimeout;
  if (auto ok = rig.configure(configuration); !ok) return fail(ok.error());
  const RigDefinition& definition = rig.definition();
  CaptureSummary summary;
  for (std::size_t group = 0; group < definition.schedule.size(); ++group) {
    // Frames are kept in memory while the group fires and written (PNG-encoded, on every
    // core) once it is done, so that writing never holds up the rig's pace.
    std::vector<Frame> captured;
    auto report = rig.capture(group, [&](Frame&& frame) -> Status {
      captured.push_back(std::move(frame));
      return {};
    });
    if (!report) return fail(report.error().context("group " + std::to_string(group)));
    if (auto written = addFrames(writer, captured); !written) return fail(written.error());
    summary.frames += report->frames;
    summary.headsMissing.insert(summary.headsMissing.end(), report->headsMissing.begin(), report->headsMissing.end());
    if (options.onGroupDone) options.onGroupDone(group + 1, definition.schedule.size());
  }
  summary.headsCaptured = definition.heads.size() - summary.headsMissing.size();
  return summary;
}

}  // namespace

Result<CaptureSummary> captureRecording(Rig& rig, const std::filesystem::path& out, const CaptureOptions& options) {
  auto writer = RecordingWriter::create(out, rig.definition(), options.createdBy);
  if (!writer) return fail(writer.error());
  // Events are recorded with the frames: a field recording keeps what happened during it.
  rig.setEventHandler([&](const RigEvent& event) {
    writer->addEvent(toRecordedEvent(event));
    if (options.onEvent) options.onEvent(event);
  });
  auto summary = captureGroups(rig, *writer, options);
  rig.close();
  // The handler refers to this call's writer: it goes with it.
  rig.setEventHandler({});
  if (!summary) return fail(summary.error());
  if (auto ok = writer->finish(); !ok) return fail(ok.error());
  return summary;
}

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

}  // namespace scanstation
