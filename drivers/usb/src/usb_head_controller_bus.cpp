#include "scanstation/drivers/usb/usb_head_controller_bus.hpp"

#include <libusb.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include "libusb_transport.hpp"
#include "scanstation/common/logging.hpp"
#include "scanstation/drivers/usb/head_controller_protocol.hpp"
#include "scanstation/drivers/usb/usb_head_controller.hpp"

namespace scanstation {
namespace {

std::shared_ptr<spdlog::logger> log() {
  static const auto logger_ = logger("usb");
  return logger_;
}

// How long the bus's thread waits in libusb at a time: it also wakes at once when the bus is
// destroyed (libusb_interrupt_event_handler), so this only bounds the latency of a lost wake-up.
constexpr timeval kEventWait{0, 100'000};
// The longest wait for libusb to hand back a cancelled status transfer of a device that left.
constexpr int kCancelWaits = 20;

// One controller device that is open: its handle, its status transfer on EP 0x81 and the
// transport its controller object talks through. Touched by the bus's thread only, except
// `statusInFlight` and `report`, which libusb's callback writes from whichever thread handles
// events.
struct OpenDevice {
  libusb_device* device = nullptr;
  libusb_device_handle* handle = nullptr;
  libusb_transfer* statusTransfer = nullptr;
  std::atomic<bool> statusInFlight{false};
  std::uint8_t report[head_protocol::kStatusReportSize] = {};
  std::string serial;
  std::shared_ptr<LibusbTransport> transport;
  std::shared_ptr<UsbHeadController> controller;
  class LibusbBus* bus = nullptr;
};

class LibusbBus final : public HeadControllerBus {
 public:
  explicit LibusbBus(libusb_context* context) : context_(context) {}
  ~LibusbBus() override;

  Status start(const UsbIds& ids);

  Result<std::vector<std::string>> list() override;
  Result<std::shared_ptr<HeadController>> controller(const std::string& serial) override;
  void setHotplugHandler(std::function<void(const Arrival&)> handler) override;
  void setStatusHandler(std::function<void(const std::string&, const ControllerStatus&)> handler) override;

  // libusb's callbacks (from whichever thread handles events): they only queue; the bus's
  // thread does the work outside libusb's event handling, where synchronous requests are allowed.
  static int LIBUSB_CALL onHotplug(libusb_context*, libusb_device* device, libusb_hotplug_event event, void* bus);
  static void LIBUSB_CALL onStatusReport(libusb_transfer* transfer);

 private:
  struct HotplugEvent {
    libusb_device* device;  // referenced while queued
    bool arrived;
  };
  struct StatusReport {
    std::string serial;
    std::vector<std::uint8_t> bytes;
  };

  void run();
  void processQueued();
  void arrive(libusb_device* device);
  void leave(libusb_device* device);
  // Lets go of the device; false when libusb did not hand back its status transfer.
  bool close(OpenDevice& open, const std::string& reason);
  std::shared_ptr<UsbHeadController> controllerFor(const std::string& serial);
  void submitStatusTransfer(OpenDevice& open);
  void notify(const Arrival& arrival);

  libusb_context* context_;
  libusb_hotplug_callback_handle hotplug_ = 0;
  bool hotplugRegistered_ = false;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::vector<std::unique_ptr<OpenDevice>> open_;  // the bus's thread only
  std::vector<std::unique_ptr<OpenDevice>> leaked_;  // closed, their status transfer never handed back

  std::mutex mutex_;  // guards everything below
  std::map<std::string, std::shared_ptr<UsbHeadController>> controllers_;
  std::set<std::string> present_;
  std::deque<HotplugEvent> hotplugQueue_;
  std::deque<StatusReport> reportQueue_;
  std::function<void(const Arrival&)> hotplugHandler_;
  std::function<void(const std::string&, const ControllerStatus&)> statusHandler_;
};

int LIBUSB_CALL LibusbBus::onHotplug(libusb_context*, libusb_device* device, libusb_hotplug_event event, void* bus) {
  auto* self = static_cast<LibusbBus*>(bus);
  std::lock_guard lock(self->mutex_);
  self->hotplugQueue_.push_back({libusb_ref_device(device), event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED});
  return 0;  // stay registered
}

void LIBUSB_CALL LibusbBus::onStatusReport(libusb_transfer* transfer) {
  auto* open = static_cast<OpenDevice*>(transfer->user_data);
  if (transfer->status != LIBUSB_TRANSFER_COMPLETED) {
    // Cancelled (the device is being closed), gone, or an error: not submitted again, so a
    // failing endpoint cannot spin. The device's leaving is reported by hotplug.
    if (transfer->status != LIBUSB_TRANSFER_CANCELLED && transfer->status != LIBUSB_TRANSFER_NO_DEVICE)
      log()->warn("head controller {}: status endpoint 0x81 stopped (transfer status {})", open->serial,
                  static_cast<int>(transfer->status));
    open->statusInFlight = false;
    return;
  }
  {
    std::lock_guard lock(open->bus->mutex_);
    open->bus->reportQueue_.push_back(
        {open->serial, std::vector<std::uint8_t>(open->report, open->report + transfer->actual_length)});
  }
  if (const int submitted = libusb_submit_transfer(transfer); submitted != 0) {
    open->statusInFlight = false;
    log()->warn("head controller {}: status endpoint 0x81 could not be read again: {}", open->serial,
                libusbErrorText(submitted));
  }
}

Status LibusbBus::start(const UsbIds& ids) {
  const int registered = libusb_hotplug_register_callback(
      context_, LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT, LIBUSB_HOTPLUG_ENUMERATE,
      ids.vendor, ids.product, LIBUSB_HOTPLUG_MATCH_ANY, &LibusbBus::onHotplug, this, &hotplug_);
  if (registered != LIBUSB_SUCCESS)
    return fail(ErrorCode::Io, "USB head controllers: libusb cannot watch for hotplug: " + libusbErrorText(registered));
  hotplugRegistered_ = true;
  // The controllers plugged in now were queued by the registration (ENUMERATE): open them
  // here, so that list() names them once the bus is open.
  processQueued();
  thread_ = std::thread([this] { run(); });
  return {};
}

LibusbBus::~LibusbBus() {
  stopping_ = true;
  if (thread_.joinable()) {
    libusb_interrupt_event_handler(context_);
    thread_.join();
  }
  if (hotplugRegistered_) libusb_hotplug_deregister_callback(context_, hotplug_);
  for (auto& open : open_) close(*open, "the USB bus was closed");
  for (const HotplugEvent& event : hotplugQueue_) libusb_unref_device(event.device);
  libusb_exit(context_);
}

void LibusbBus::run() {
  while (!stopping_) {
    timeval wait = kEventWait;
    const int handled = libusb_handle_events_timeout_completed(context_, &wait, nullptr);
    if (handled != LIBUSB_SUCCESS && handled != LIBUSB_ERROR_INTERRUPTED)
      log()->warn("USB head controllers: libusb event handling failed: {}", libusbErrorText(handled));
    processQueued();
  }
}

void LibusbBus::processQueued() {
  for (;;) {
    std::deque<HotplugEvent> hotplug;
    std::deque<StatusReport> reports;
    std::function<void(const std::string&, const ControllerStatus&)> statusHandler;
    {
      std::lock_guard lock(mutex_);
      hotplug.swap(hotplugQueue_);
      reports.swap(reportQueue_);
      statusHandler = statusHandler_;
    }
    if (hotplug.empty() && reports.empty()) return;
    for (const StatusReport& report : reports) {
      auto status = head_protocol::decodeStatusReport(report.bytes);
      if (!status)
        log()->warn("head controller {}: endpoint 0x81: {}", report.serial, status.error().message);
      else if (statusHandler)
        statusHandler(report.serial, *status);
    }
    for (const HotplugEvent& event : hotplug) {
      if (event.arrived)
        arrive(event.device);
      else
        leave(event.device);
      libusb_unref_device(event.device);
    }
  }
}

std::shared_ptr<UsbHeadController> LibusbBus::controllerFor(const std::string& serial) {
  std::lock_guard lock(mutex_);
  auto& controller = controllers_[serial];
  if (!controller) controller = std::make_shared<UsbHeadController>(serial);
  return controller;
}

void LibusbBus::submitStatusTransfer(OpenDevice& open) {
  open.statusTransfer = libusb_alloc_transfer(0);
  if (!open.statusTransfer) {
    log()->warn("head controller {}: no memory for the status transfer; status reports are not read", open.serial);
    return;
  }
  // No timeout: a report comes when anything changes, and at least once a second.
  libusb_fill_interrupt_transfer(open.statusTransfer, open.handle, head_protocol::kStatusEndpoint, open.report,
                                 sizeof open.report, &LibusbBus::onStatusReport, &open, 0);
  open.statusInFlight = true;
  if (const int submitted = libusb_submit_transfer(open.statusTransfer); submitted != 0) {
    open.statusInFlight = false;
    log()->warn("head controller {}: status endpoint 0x81 cannot be read: {}", open.serial,
                libusbErrorText(submitted));
  }
}

void LibusbBus::arrive(libusb_device* device) {
  // The registration's enumeration and a udev "add" can both report one device.
  for (const auto& open : open_)
    if (open->device == device) return;
  const std::string where = "USB device on bus " + std::to_string(libusb_get_bus_number(device)) + " address " +
                            std::to_string(libusb_get_device_address(device));
  libusb_device_descriptor descriptor{};
  if (const int got = libusb_get_device_descriptor(device, &descriptor); got != 0) {
    log()->warn("{}: cannot read its device descriptor: {}", where, libusbErrorText(got));
    return;
  }
  auto open = std::make_unique<OpenDevice>();
  open->bus = this;
  open->device = libusb_ref_device(device);
  if (const int opened = libusb_open(device, &open->handle); opened != 0) {
    log()->warn("{}: cannot be opened: {} (see docs/drivers/usb-head-controller.md: the udev rule)", where,
                libusbErrorText(opened));
    libusb_unref_device(open->device);
    return;
  }
  unsigned char serial[256] = {};
  const int length = descriptor.iSerialNumber == 0
                         ? LIBUSB_ERROR_NOT_FOUND
                         : libusb_get_string_descriptor_ascii(open->handle, descriptor.iSerialNumber, serial,
                                                              sizeof serial - 1);
  const int claimed = length > 0 ? libusb_claim_interface(open->handle, head_protocol::kInterface) : length;
  if (length <= 0 || claimed != 0) {
    log()->warn("{}: {}: {}", where, length <= 0 ? "cannot read its serial number string" : "cannot claim interface 0",
                libusbErrorText(length <= 0 ? length : claimed));
    libusb_close(open->handle);
    libusb_unref_device(open->device);
    return;
  }
  open->serial.assign(reinterpret_cast<const char*>(serial), static_cast<std::size_t>(length));
  submitStatusTransfer(*open);
  open->transport = std::make_shared<LibusbTransport>(open->handle);
  open->controller = controllerFor(open->serial);
  const Status attached = open->controller->attach(open->transport);
  OpenDevice& kept = *open_.emplace_back(std::move(open));
  if (!attached) {
    log()->warn("{}: {}", where, attached.error().message);
    return;
  }
  log()->info("head controller {} arrived ({})", kept.serial, where);
  {
    std::lock_guard lock(mutex_);
    present_.insert(kept.serial);
  }
  notify({kept.serial, true});
}

void LibusbBus::leave(libusb_device* device) {
  for (auto it = open_.begin(); it != open_.end(); ++it) {
    if ((*it)->device != device) continue;
    const std::string serial = (*it)->serial;
    std::unique_ptr<OpenDevice> gone = std::move(*it);
    open_.erase(it);
    // A status transfer libusb has not handed back still points into it: it is kept until
    // libusb is gone.
    if (!close(*gone, "it left the bus")) leaked_.push_back(std::move(gone));
    log()->info("head controller {} left the bus", serial);
    notify({serial, false});
    return;
  }
}

bool LibusbBus::close(OpenDevice& open, const std::string& reason) {
  // The controller lets go of the transport first (waiting for a request in progress), so
  // nothing uses the handle once it is closed.
  open.controller->detach(reason);
  open.transport.reset();
  {
    std::lock_guard lock(mutex_);
    present_.erase(open.serial);
  }
  if (open.statusTransfer) {
    if (open.statusInFlight) libusb_cancel_transfer(open.statusTransfer);
    for (int wait = 0; open.statusInFlight && wait < kCancelWaits; ++wait) {
      timeval tv = kEventWait;
      libusb_handle_events_timeout_completed(context_, &tv, nullptr);
    }
    if (open.statusInFlight)
      log()->error("head controller {}: libusb did not hand back its status transfer; it is leaked", open.serial);
    else
      libusb_free_transfer(open.statusTransfer);
  }
  libusb_release_interface(open.handle, head_protocol::kInterface);
  libusb_close(open.handle);
  libusb_unref_device(open.device);
  return !open.statusInFlight;
}

void LibusbBus::notify(const Arrival& arrival) {
  std::function<void(const Arrival&)> handler;
  {
    std::lock_guard lock(mutex_);
    handler = hotplugHandler_;
  }
  if (handler) handler(arrival);
}

Result<std::vector<std::string>> LibusbBus::list() {
  std::lock_guard lock(mutex_);
  return std::vector<std::string>(present_.begin(), present_.end());
}

Result<std::shared_ptr<HeadController>> LibusbBus::controller(const std::string& serial) {
  if (serial.empty()) return fail(ErrorCode::InvalidInput, "USB head controllers: an empty serial names no controller");
  return std::shared_ptr<HeadController>(controllerFor(serial));
}

void LibusbBus::setHotplugHandler(std::function<void(const Arrival&)> handler) {
  std::lock_guard lock(mutex_);
  hotplugHandler_ = std::move(handler);
}

void LibusbBus::setStatusHandler(std::function<void(const std::string&, const ControllerStatus&)> handler) {
  std::lock_guard lock(mutex_);
  statusHandler_ = std::move(handler);
}

}  // namespace

Result<std::unique_ptr<HeadControllerBus>> openUsbHeadControllerBus(UsbIds ids) {
  libusb_context* context = nullptr;
  if (const int started = libusb_init(&context); started != 0)
    return fail(ErrorCode::Io, "USB head controllers: libusb cannot start: " + libusbErrorText(started));
  if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
    libusb_exit(context);
    return fail(ErrorCode::Unsupported, "USB head controllers: this libusb has no hotplug support");
  }
  auto bus = std::make_unique<LibusbBus>(context);
  if (auto started = bus->start(ids); !started) return fail(started.error());
  return std::unique_ptr<HeadControllerBus>(std::move(bus));
}

}  // namespace scanstation
