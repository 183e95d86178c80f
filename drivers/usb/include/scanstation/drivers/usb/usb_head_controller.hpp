#pragma once
// One head's controller, speaking docs/head-controller-protocol.md over a UsbTransport.
// The object outlives its device: the bus attaches a transport when a device with this serial
// arrives and detaches it when it leaves; in between every request fails with Disconnected.
//
// Threads: requests come from any thread and are serialised by one mutex; attach and detach
// come from the bus's thread and wait for a request in progress to finish.

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "scanstation/drivers/head_controller.hpp"
#include "scanstation/drivers/usb/usb_transport.hpp"

namespace scanstation {

class UsbHeadController final : public HeadController {
 public:
  // The protocol's waiting rule: 100 ms per try, 3 tries, for a timeout only.
  static constexpr std::chrono::milliseconds kRequestTimeout{100};
  static constexpr int kTries = 3;

  explicit UsbHeadController(std::string serial);

  const std::string& serial() const override { return serial_; }
  bool connected() const override;
  Result<ControllerIdentity> identify() override;
  Status selectPattern(int index) override;
  Status setProjector(int intensityPerMille) override;
  Status setExposureSync(int exposureUs, int strobeDelayUs) override;
  Result<ControllerStatus> status() override;
  Status clearFaults(std::uint16_t faults) override;

  // The device with this serial is here (again), reached through `transport`. A device that
  // has been attached before is identified and given its configuration again (the last
  // EXPOSURE_SYNC, then PROJECTOR 0); if that fails it stays disconnected, with the reason.
  Status attach(std::shared_ptr<UsbTransport> transport);
  // The device left (`reason` says how); requests fail with Disconnected from now on.
  void detach(const std::string& reason);

 private:
  struct ExposureSync {
    int exposureUs = 0;
    int strobeDelayUs = 0;
  };
  // One request with the protocol's retries; the caller holds mutex_.
  Result<std::vector<std::uint8_t>> transfer(const ControlSetup& setup);
  Status send(const Result<ControlSetup>& setup);
  Result<ControllerIdentity> identifyLocked();
  Status restoreConfiguration();
  std::string describe(const ControlSetup& setup) const;

  const std::string serial_;
  mutable std::mutex mutex_;
  std::shared_ptr<UsbTransport> transport_;  // null while disconnected
  std::string disconnectedBecause_ = "never seen on the bus";
  bool seenBefore_ = false;
  std::optional<ExposureSync> exposureSync_;  // what to send again after a replug
};

}  // namespace scanstation
