#pragma once
// One scan's capture: every group of the rig's schedule fired in turn, each frame and each
// rig event written into a new recording, which appears under its final name only when the
// whole capture succeeded.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "scanstation/drivers/rig.hpp"
#include "scanstation/fusion/scan_processor.hpp"
#include "scanstation/io/recording.hpp"

namespace scanstation {

struct CaptureOptions {
  Microseconds frameTimeout{500'000};
  std::string createdBy = "scanstation";
  // Called on the capturing thread after each group is written: (groups done, groups in all).
  std::function<void(std::size_t, std::size_t)> onGroupDone;
  // Called for every rig event, after it is added to the recording (may come from the rig's
  // own thread).
  std::function<void(const RigEvent&)> onEvent;
};

struct CaptureSummary {
  std::size_t frames = 0;
  std::size_t headsCaptured = 0;
  std::vector<std::string> headsMissing;
};

// Opens, configures and closes `rig` around the capture. A failure names the group.
Result<CaptureSummary> captureRecording(Rig& rig, const std::filesystem::path& out, const CaptureOptions& options);

// Every frame of every head of a recording, decoded into memory (on all cores), as the
// ScanProcessor takes them.
Result<std::vector<HeadCapture>> loadCaptures(const Recording& recording);

}  // namespace scanstation
