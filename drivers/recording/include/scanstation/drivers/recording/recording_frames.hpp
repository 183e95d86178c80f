#pragma once
// What a rig delivers, as a recording keeps it: its frames written after each group (PNG, on
// every core), its events in the manifest. For every writer of recordings from a rig (a scan's
// capture, the recording rig's tee).

#include <span>

#include "scanstation/drivers/rig.hpp"
#include "scanstation/io/recording.hpp"

namespace scanstation {

// Encodes and writes every frame on all cores; the first failure is returned.
Status addFrames(RecordingWriter& writer, std::span<const Frame> frames);
RecordedEvent toRecordedEvent(const RigEvent& event);

}  // namespace scanstation
