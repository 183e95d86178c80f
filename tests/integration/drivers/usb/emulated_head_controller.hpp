#pragma once
// An emulated head controller for tests against umockdev: a sysfs USB device (0x1209:0x5CA1,
// the descriptors of docs/head-controller-protocol.md) and a usbdevfs ioctl handler on its
// /dev/bus/usb node that models the controller, so the real libusb code path talks to it.
//
// It answers the string descriptors (its serial), IDENTIFY and GET_STATUS; it keeps the state
// that SELECT_PATTERN, PROJECTOR, EXPOSURE_SYNC and CLEAR_FAULTS set, STALLs a bad value or an
// unknown request as the protocol says, and sends a status report on EP 0x81 whenever its state
// changes (and on sendStatusReport()). It can stop answering (the host's transfers then time
// out), and be unplugged and plugged in again (uevents, which libusb's hotplug sees).
//
// Any number of them can share one testbed (give each its own bus/device number); add them
// before the code under test creates its libusb context. The handler runs on umockdev's
// thread; every method here may be called from any thread.

#include <umockdev.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scanstation/common/error.hpp"

namespace scanstation::emulated {

struct HeadControllerSpec {
  std::string serial = "TC2-H01";
  int busNumber = 1;
  int deviceNumber = 2;
  int patternCount = 23;
  int projectorWidth = 1280;
  int projectorHeight = 800;
  int protocolVersion = 1;
};

// Only the sysfs device (descriptors, attributes, /dev node), no handler: for a test that
// attaches its own, e.g. umockdev's pcap replay. Returns the device's sysfs path.
Result<std::string> addHeadControllerDevice(UMockdevTestbed* testbed, const HeadControllerSpec& spec);
// "/dev/bus/usb/BBB/DDD" of this spec.
std::string deviceNode(const HeadControllerSpec& spec);

class EmulatedHeadController {
 public:
  // A control request as the controller received it.
  struct Request {
    std::chrono::microseconds at{0};  // since the controller was added
    std::uint8_t requestType = 0;
    std::uint8_t request = 0;
    std::uint16_t value = 0;
    std::uint16_t index = 0;
    std::uint16_t length = 0;
    bool stalled = false;   // refused
    bool answered = true;   // false: received while not answering
  };
  // The projector after each change (and at power-up).
  struct ProjectorState {
    std::chrono::microseconds at{0};
    int intensityPerMille = 0;
    int pattern = 0;
  };

  // Adds the device to `testbed` and attaches the model to its node.
  static Result<std::unique_ptr<EmulatedHeadController>> add(UMockdevTestbed* testbed, const HeadControllerSpec& spec);
  ~EmulatedHeadController();
  EmulatedHeadController(const EmulatedHeadController&) = delete;
  EmulatedHeadController& operator=(const EmulatedHeadController&) = delete;

  const HeadControllerSpec& spec() const;
  const std::string& syspath() const;

  std::vector<Request> requests() const;
  // The vendor requests only (the protocol's; not the string descriptors libusb reads).
  std::vector<Request> protocolRequests() const;
  ProjectorState projector() const;
  std::vector<ProjectorState> projectorHistory() const;
  struct Exposure {
    int exposureTensOfUs = 0;  // 0: never set
    int strobeDelayUs = 0;
  };
  Exposure exposure() const;

  void setTemperature(double celsius);
  void setFaults(std::uint16_t faults);  // sends a status report
  void sendStatusReport();
  // false: control transfers are received but never completed (the host times out).
  void setAnswering(bool answering);
  // Every transfer ends with "no device", then a "remove" uevent.
  void unplug();
  // Powers up again (projector off, pattern 0, exposure unset, faults clear), then an "add" uevent.
  void replug();

 private:
  struct Model;
  explicit EmulatedHeadController(std::unique_ptr<Model> model);
  std::unique_ptr<Model> model_;
};

}  // namespace scanstation::emulated
