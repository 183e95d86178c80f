#include "scanstation/drivers/recording/recording_frames.hpp"

#include "scanstation/common/parallel.hpp"

namespace scanstation {

Status addFrames(RecordingWriter& writer, std::span<const Frame> frames) {
  return parallelFor(frames.size(), 0, [&](std::size_t i) {
    const Frame& frame = frames[i];
    return writer.addFrame({frame.headId, frame.index, frame.exposureUs, frame.timestamp.count()}, frame.image);
  });
}

RecordedEvent toRecordedEvent(const RigEvent& event) {
  return {event.timestamp.count(), std::string(toString(event.kind)), event.headId, event.message};
}

}  // namespace scanstation
