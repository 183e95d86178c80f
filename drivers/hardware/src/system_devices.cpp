#include "scanstation/drivers/hardware/system_devices.hpp"

#include <algorithm>

#include "scanstation/drivers/gpio/gpio_station_lines.hpp"
#include "scanstation/drivers/usb/usb_head_controller_bus.hpp"
#include "scanstation/drivers/v4l2/v4l2_camera.hpp"

namespace scanstation {
namespace {

class SystemDevices final : public HardwareDevices {
 public:
  explicit SystemDevices(std::shared_ptr<Clock> clock) : clock_(std::move(clock)) {}

  Result<std::unique_ptr<StationLines>> openLines(const StationWiring& wiring) override {
    return openGpioStationLines(wiring.lines, clock_);
  }
  Result<std::unique_ptr<HeadControllerBus>> openControllerBus() override { return openUsbHeadControllerBus(); }
  Result<std::unique_ptr<Camera>> openCamera(const HeadWiring& head) override { return openV4l2Camera(head.camera); }

 private:
  std::shared_ptr<Clock> clock_;
};

void listCameras(const StationWiring& wiring, DeviceReport& report) {
  auto cameras = listV4l2Cameras();
  if (!cameras) {
    report.missing.push_back("cameras: " + cameras.error().message);
    return;
  }
  std::vector<std::string> seen;
  for (const V4l2CameraInfo& camera : *cameras) {
    const CameraIdentity& id = camera.identity;
    const auto head = std::ranges::find_if(wiring.heads, [&](const HeadWiring& h) {
      return h.camera == id.serial || h.camera == id.path || h.camera == camera.node;
    });
    if (head != wiring.heads.end()) seen.push_back(head->headId);
    std::string detail = camera.problem;
    if (detail.empty()) {
      detail = id.card + ", " + id.busInfo + ", serial " + (id.serial.empty() ? "none" : id.serial) + ",";
      for (const auto& format : camera.formats) detail += " " + format;
    }
    report.found.push_back({"camera", id.path, detail, head != wiring.heads.end() ? head->headId : ""});
  }
  for (const HeadWiring& head : wiring.heads)
    if (std::ranges::find(seen, head.headId) == seen.end())
      report.missing.push_back("head " + head.headId + ": camera " + head.camera + " is not plugged in");
}

void listControllers(const StationWiring& wiring, DeviceReport& report) {
  auto bus = openUsbHeadControllerBus();
  auto serials = bus ? (*bus)->list() : Result<std::vector<std::string>>(fail(bus.error()));
  if (!serials) {
    report.missing.push_back("head controllers: " + serials.error().message);
    return;
  }
  for (const std::string& serial : *serials) {
    const auto head = std::ranges::find(wiring.rig.heads, serial, &Head::serial);
    std::string detail = "not in rig " + wiring.rig.name;
    if (head != wiring.rig.heads.end()) {
      auto controller = (*bus)->controller(serial);
      auto identity = controller ? (*controller)->identify() : Result<ControllerIdentity>(fail(controller.error()));
      detail = identity ? describe(*identity) : identity.error().message;
    }
    report.found.push_back({"controller", serial, detail, head != wiring.rig.heads.end() ? head->id : ""});
  }
  for (const Head& head : wiring.rig.heads)
    if (std::ranges::find(*serials, head.serial) == serials->end())
      report.missing.push_back("head " + head.id + ": controller " + head.serial + " is not on the USB bus");
}

void listLines(const StationWiring& wiring, DeviceReport& report) {
  auto chips = listGpioChips();
  if (!chips) {
    report.missing.push_back("GPIO: " + chips.error().message);
    return;
  }
  const std::string& wanted = wiring.lines.chip;
  const auto chip = std::ranges::find_if(*chips, [&](const GpioChipInfo& c) { return c.name == wanted || c.label == wanted || c.path == wanted; });
  if (chip == chips->end()) {
    std::string unreadable;
    for (const auto& c : *chips)
      if (!c.problem.empty()) unreadable += "; " + c.path + ": " + c.problem;
    report.missing.push_back("GPIO: no chip named or labelled '" + wanted + "'" + unreadable);
    return;
  }
  if (!chip->problem.empty()) report.missing.push_back("GPIO " + chip->name + ": " + chip->problem);
  const StationLineNames& names = wiring.lines;
  std::vector<std::pair<std::string, std::string>> wired = {
      {names.trigger, ""}, {names.doorInterlock, ""}, {names.emergencyStop, ""},
      {names.lampIdle, ""}, {names.lampCapturing, ""}, {names.lampFault, ""}};
  for (const auto& [head, line] : names.strobes) wired.emplace_back(line, head);
  for (const auto& [line, head] : wired) {
    const auto info = std::ranges::find(chip->lines, line, &GpioLineInfo::name);
    if (info == chip->lines.end()) {
      report.missing.push_back("GPIO " + chip->name + ": no line named " + line);
      continue;
    }
    report.found.push_back({"gpio line", chip->name + "/" + line,
                            "offset " + std::to_string(info->offset) + (info->consumer.empty() ? ", free" : ", held by " + info->consumer),
                            head});
  }
}

}  // namespace

std::shared_ptr<HardwareDevices> systemHardwareDevices(std::shared_ptr<Clock> clock) {
  return std::make_shared<SystemDevices>(std::move(clock));
}

DeviceReport listDevices(const StationWiring& wiring) {
  DeviceReport report;
  listCameras(wiring, report);
  listControllers(wiring, report);
  listLines(wiring, report);
  return report;
}

}  // namespace scanstation
