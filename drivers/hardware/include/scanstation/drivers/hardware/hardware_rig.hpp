#pragma once
// The real rig: the backend of the hardware interface that composes, per the station's wiring,
// each head's camera and projector controller and the GPIO board's lines, and runs the capture
// schedule with them (docs/hardware-rig.md).
//
// One group's capture: every head of the group gets its exposure sync and its projector on;
// then for each pattern of the set, SELECT_PATTERN on every head, one trigger pulse, and one
// frame from each camera; at the end, or on any failure, every projector off. The safety lines
// are watched throughout, in waits of at most kSafetyPoll: an interlock or emergency stop that
// opens turns every lit projector off and ends the capture, well within 50 ms.
//
// Threads: everything runs on the controlling thread; the controller bus's hotplug and status
// reports are queued and handled there, so that no event is emitted from another thread and
// closing never waits on a handler. abort() is seen within kSafetyPoll.

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "scanstation/drivers/camera.hpp"
#include "scanstation/drivers/hardware/station_wiring.hpp"
#include "scanstation/drivers/head_controller.hpp"
#include "scanstation/drivers/rig.hpp"
#include "scanstation/drivers/station_lines.hpp"

namespace scanstation {

// Where the hardware rig gets its devices from: the real backends (V4L2, libusb, libgpiod), or a
// test's.
class HardwareDevices {
 public:
  virtual ~HardwareDevices() = default;
  virtual Result<std::unique_ptr<StationLines>> openLines(const StationWiring& wiring) = 0;
  virtual Result<std::unique_ptr<HeadControllerBus>> openControllerBus() = 0;
  virtual Result<std::unique_ptr<Camera>> openCamera(const HeadWiring& head) = 0;
};

// What `scanstation selftest` reports of one head.
struct HeadSelfTest {
  std::string headId;
  bool passed = false;
  std::string identity;        // "firmware 1.3, 1024x768, 22 patterns"
  double temperatureC = 0;
  double darkMean = 0;         // mean grey of a frame with the projector off
  double litMean = 0;          // ... and with it showing white
  double litGain = 0;          // how much the brightest twentieth of the pixels gained when lit
  std::vector<std::string> problems;
};

class HardwareRig final : public Rig {
 public:
  // The longest the capture goes without looking at the safety lines, outside a USB request.
  static constexpr Microseconds kSafetyPoll{2'000};
  // The brightest twentieth of a lit frame's pixels must be at least this much brighter than in
  // a dark one: the subject (or the target the service engineer holds up) fills only part of a
  // head's view, so the mean would say little.
  static constexpr double kSelfTestContrast = 20;

  static std::unique_ptr<HardwareRig> create(StationWiring wiring, std::shared_ptr<HardwareDevices> devices,
                                             std::shared_ptr<Clock> clock);
  ~HardwareRig() override;

  // Checks every connected head: identify, temperature, a dark and a lit frame, each within
  // `frameTimeout`. The rig must be open and the safety lines closed (the projectors light);
  // one that opens ends the test.
  Result<std::vector<HeadSelfTest>> selfTest(Microseconds frameTimeout);

 private:
  struct HeadSlot;
  // What the controller bus's thread reports, handled on the controlling thread.
  struct BusEvent {
    std::string serial;
    std::optional<bool> arrived;             // hotplug
    std::optional<ControllerStatus> status;  // a status report
  };
  HardwareRig(StationWiring wiring, std::shared_ptr<HardwareDevices> devices, std::shared_ptr<Clock> clock);

  Status doOpen() override;
  Result<std::vector<HeadInfo>> doHeads() override;
  Status doConfigure(const RigConfiguration& configuration) override;
  Status doCapture(std::size_t group, const std::vector<std::string>& heads, const FrameSink& deliver) override;
  void doClose() override;

  Status openDevices();
  HeadSlot& slot(std::string_view headId);
  HeadSlot* slotOfSerial(const std::string& serial);
  std::string describe(const HeadSlot& slot) const;
  void reopenMissingCameras();
  void handleBusEvents();
  // Reports the slot's connection where it changed since the last report.
  void reportConnection(HeadSlot& slot, const std::string& why);
  void cameraLost(HeadSlot& slot, const Error& error);
  int exposureOf(const HeadSlot& slot) const;
  // The controller's identity, refused where it does not fit the rig's head.
  Result<ControllerIdentity> checkIdentity(HeadSlot& slot);
  Status startCamera(HeadSlot& slot);
  // Turns the projectors of `slots` off and stops their cameras; returns the first failure.
  Status stopHeads(const std::vector<HeadSlot*>& slots);
  // Turns off every projector this rig lit, or every one.
  void projectorsOff(bool litOnly);
  // Collects the lines' events (and the bus's), waiting up to `timeout` for the first. An opened
  // safety line turns every lit projector off, and fails the call when `failOnOpening`.
  Status watchSafety(Microseconds timeout, bool failOnOpening = true);
  // Refuses when a safety line is open now (the lines' level, not their edges).
  Status checkSafetyClosed(std::string_view what);
  // Waits until `deadline` on the rig's clock, watching the safety lines and abort().
  Status waitUntil(Microseconds deadline);
  Result<CameraFrame> awaitFrame(HeadSlot& slot, Microseconds triggeredAt, Microseconds deadline);
  Status captureFrames(const std::vector<HeadSlot*>& slots, std::size_t index, const PatternFrame& pattern,
                       const FrameSink& deliver);
  Result<CameraFrame> selfTestFrame(HeadSlot& slot, int patternIndex, int intensityPerMille, Microseconds frameTimeout);
  Result<HeadSelfTest> selfTestHead(HeadSlot& slot, Microseconds frameTimeout);

  StationWiring wiring_;
  std::shared_ptr<HardwareDevices> devices_;
  std::unique_ptr<StationLines> lines_;
  std::vector<std::unique_ptr<HeadSlot>> slots_;
  std::unique_ptr<HeadControllerBus> bus_;  // after slots_: destroyed, and its thread joined, first
  std::mutex busEventsMutex_;
  std::vector<BusEvent> busEvents_;
  std::map<std::string, bool> lastSession_;  // each head's connection when the rig last closed
  Microseconds scanStart_{0};
  Microseconds nextTrigger_{0};
};

}  // namespace scanstation
