#pragma once
// The station's real devices: V4L2 cameras, the head controllers on the USB bus (libusb) and the
// GPIO board (libgpiod), as the hardware rig opens them; and what `scanstation devices` lists.

#include <memory>
#include <string>
#include <vector>

#include "scanstation/drivers/hardware/hardware_rig.hpp"

namespace scanstation {

std::shared_ptr<HardwareDevices> systemHardwareDevices(std::shared_ptr<Clock> clock);

// What is plugged in, and how it maps onto a station's wiring.
struct DeviceReport {
  struct Item {
    std::string kind;    // "camera", "controller", "gpio line"
    std::string name;    // the camera's path, the controller's serial, "chip/LINE"
    std::string detail;  // "See3CAM_CU27, usb-0000:00:14.0-3, GREY Y16"
    std::string headId;  // the head it belongs to per the wiring; empty where none
  };
  std::vector<Item> found;
  std::vector<std::string> missing;  // what the wiring names but is not there, in words
};

DeviceReport listDevices(const StationWiring& wiring);

}  // namespace scanstation
