#pragma once
// What the hardware rig needs of one head's projector controller: the requests of
// docs/head-controller-protocol.md. The libusb backend (drivers/usb) implements it; the
// hardware rig's tests use an in-memory one.
//
// A controller object outlives its device: while the device is unplugged every request fails
// with Disconnected, and when a device with the same serial returns the same object talks to
// it again. Requests are serialised inside (the safety path may turn a projector off from
// another thread than the capture's).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "scanstation/common/error.hpp"

namespace scanstation {

struct ControllerIdentity {
  int protocolVersion = 0;
  int firmwareMajor = 0;
  int firmwareMinor = 0;
  std::uint32_t capabilities = 0;  // bits of the protocol's capability set
  int patternCount = 0;
  int projectorWidth = 0;
  int projectorHeight = 0;
  std::string serial;
};

struct ControllerStatus {
  std::uint8_t sequence = 0;
  double temperatureC = 0;
  std::uint16_t faults = 0;  // the protocol's fault bits
  int pattern = 0;
  int intensityPerMille = 0;  // 0: projector off
  std::uint32_t triggerEdges = 0;
};

// The person-readable names of the fault bits set in `faults` ("over temperature", ...), and
// the same joined into one line ("over temperature, fan stalled"; empty for none).
std::vector<std::string> faultNames(std::uint16_t faults);
std::string faultText(std::uint16_t faults);
// "firmware 1.3, 1024x768, 22 patterns".
std::string describe(const ControllerIdentity& identity);

class HeadController {
 public:
  virtual ~HeadController() = default;
  virtual const std::string& serial() const = 0;
  virtual bool connected() const = 0;
  virtual Result<ControllerIdentity> identify() = 0;
  virtual Status selectPattern(int index) = 0;
  virtual Status setProjector(int intensityPerMille) = 0;  // 0 turns it off
  virtual Status setExposureSync(int exposureUs, int strobeDelayUs) = 0;
  virtual Result<ControllerStatus> status() = 0;
  virtual Status clearFaults(std::uint16_t faults) = 0;
};

// Every controller on the bus, with hotplug.
class HeadControllerBus {
 public:
  struct Arrival {
    std::string serial;
    bool arrived = false;  // false: it left
  };
  virtual ~HeadControllerBus() = default;
  // The serials of the controllers plugged in now.
  virtual Result<std::vector<std::string>> list() = 0;
  // The controller with this serial, plugged in or not (see HeadController).
  virtual Result<std::shared_ptr<HeadController>> controller(const std::string& serial) = 0;
  // Called, from the bus's own thread, when a controller arrives or leaves (after the
  // controller object has already reconnected or marked itself disconnected).
  virtual void setHotplugHandler(std::function<void(const Arrival&)> handler) = 0;
  // Status reports pushed by a controller on its interrupt endpoint, from the bus's thread.
  virtual void setStatusHandler(std::function<void(const std::string& serial, const ControllerStatus&)> handler) = 0;
};

}  // namespace scanstation
