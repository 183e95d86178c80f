#pragma once
// Tees what a rig captures into a recording, so that scans taken in the field become regression
// data for the simulated rig: a wrapper round any rig that is itself a rig. Each session (open
// to close) whose captures all succeeded becomes one recording folder under the field folder; a
// session in which a capture failed leaves nothing (the recording would not replay).
//
// The frames are PNG-encoded after each group, on every core, never while the group fires, so
// that teeing does not slow the rig's pace.

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "scanstation/drivers/rig.hpp"
#include "scanstation/io/recording.hpp"

namespace scanstation {

class RecordingRig final : public Rig {
 public:
  static std::unique_ptr<RecordingRig> create(std::unique_ptr<Rig> inner, std::filesystem::path fieldFolder,
                                              std::shared_ptr<Clock> clock);
  ~RecordingRig() override;

  // The recordings written so far, oldest first.
  std::vector<std::filesystem::path> written() const;

 private:
  RecordingRig(std::unique_ptr<Rig> inner, std::filesystem::path fieldFolder, std::shared_ptr<Clock> clock);

  Status doOpen() override;
  Result<std::vector<HeadInfo>> doHeads() override;
  Status doConfigure(const RigConfiguration& configuration) override;
  Status doCapture(std::size_t group, const std::vector<std::string>& heads, const FrameSink& deliver) override;
  void doAbort() override;
  void doClose() override;

  std::filesystem::path nextFolder() const;

  std::unique_ptr<Rig> inner_;
  std::filesystem::path fieldFolder_;
  std::optional<RecordingWriter> writer_;
  std::filesystem::path writing_;
  std::size_t groupsCaptured_ = 0;
  bool failed_ = false;  // a capture or a write failed: this session is not kept
  mutable std::mutex mutex_;  // guards writer_'s events and written_
  std::vector<std::filesystem::path> written_;
};

}  // namespace scanstation
