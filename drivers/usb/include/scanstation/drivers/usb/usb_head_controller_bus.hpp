#pragma once
// The head controllers on the station's USB buses, through libusb-1.0, with hotplug
// (docs/head-controller-protocol.md, docs/drivers/usb-head-controller.md).

#include <cstdint>
#include <memory>

#include "scanstation/common/error.hpp"
#include "scanstation/drivers/head_controller.hpp"

namespace scanstation {

// The vendor and product id the controllers are found by (the protocol's defaults; a rig
// definition may pin another product id).
struct UsbIds {
  std::uint16_t vendor = 0x1209;
  std::uint16_t product = 0x5CA1;
};

// Opens libusb, finds every controller with these ids that is plugged in now (each opened and
// its interface claimed; list() names them as soon as this returns), and starts the bus's
// thread, which handles hotplug and the status reports of EP 0x81 until the bus is destroyed.
// Fails with Io when libusb cannot start or cannot watch for hotplug.
Result<std::unique_ptr<HeadControllerBus>> openUsbHeadControllerBus(UsbIds ids = {});

}  // namespace scanstation
