#include "emulated_head_controller.hpp"

#include <linux/usbdevice_fs.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <utility>

namespace scanstation::emulated {
namespace {

using Bytes = std::vector<std::uint8_t>;

constexpr std::uint8_t kUrbTypeInterrupt = USBDEVFS_URB_TYPE_INTERRUPT;
constexpr std::uint8_t kUrbTypeControl = USBDEVFS_URB_TYPE_CONTROL;

std::string hex(const Bytes& bytes) {
  std::string text;
  char pair[3];
  for (const std::uint8_t b : bytes) {
    std::snprintf(pair, sizeof pair, "%02x", b);
    text += pair;
  }
  return text;
}

void put16(Bytes& bytes, std::size_t at, unsigned value) {
  bytes[at] = static_cast<std::uint8_t>(value & 0xFF);
  bytes[at + 1] = static_cast<std::uint8_t>((value >> 8) & 0xFF);
}

// The device descriptor and configuration 1 (interface 0, class 0xFF; EP 0x81 interrupt IN,
// 16 bytes, 10 ms) that docs/head-controller-protocol.md describes.
Bytes descriptors() {
  return {
      0x12, 0x01, 0x00, 0x02, 0x00, 0x00, 0x00, 0x40, 0x09, 0x12, 0xA1, 0x5C, 0x00, 0x01, 0x01, 0x02, 0x03, 0x01,
      0x09, 0x02, 0x19, 0x00, 0x01, 0x01, 0x00, 0x80, 0x32,  // configuration, 25 bytes in all
      0x09, 0x04, 0x00, 0x00, 0x01, 0xFF, 0x00, 0x00, 0x00,  // interface 0, vendor class
      0x07, 0x05, 0x81, 0x03, 0x10, 0x00, 0x0A,              // EP 0x81, interrupt, 16 bytes, 10 ms
  };
}

Bytes stringDescriptor(const std::string& text) {
  Bytes bytes{static_cast<std::uint8_t>(2 + 2 * text.size()), 0x03};
  for (const char c : text) {
    bytes.push_back(static_cast<std::uint8_t>(c));
    bytes.push_back(0);
  }
  return bytes;
}

std::string busDevice(const HeadControllerSpec& spec) {
  char text[16];
  std::snprintf(text, sizeof text, "%03d/%03d", spec.busNumber, spec.deviceNumber);
  return text;
}

}  // namespace

std::string deviceNode(const HeadControllerSpec& spec) { return "/dev/bus/usb/" + busDevice(spec); }

Result<std::string> addHeadControllerDevice(UMockdevTestbed* testbed, const HeadControllerSpec& spec) {
  const std::string name = std::to_string(spec.busNumber) + "-" + std::to_string(spec.deviceNumber);
  const std::string syspath = "/devices/pci0000:00/0000:00:14.0/usb" + std::to_string(spec.busNumber) + "/" + name;
  // usbfs's minor numbers: 128 per bus.
  const int minor = (spec.busNumber - 1) * 128 + spec.deviceNumber - 1;
  const std::string description =
      "P: " + syspath + "\nN: bus/usb/" + busDevice(spec) + "\nE: DEVNAME=" + deviceNode(spec) +
      "\nE: DEVTYPE=usb_device\nE: DRIVER=usb\nE: SUBSYSTEM=usb\nE: PRODUCT=1209/5ca1/100\nE: BUSNUM=" +
      busDevice(spec).substr(0, 3) + "\nE: DEVNUM=" + busDevice(spec).substr(4) +
      "\nA: busnum=" + std::to_string(spec.busNumber) + "\nA: devnum=" + std::to_string(spec.deviceNumber) +
      "\nA: speed=480\nA: bConfigurationValue=1\nA: bNumConfigurations=1\nA: idVendor=1209\nA: idProduct=5ca1"
      "\nA: manufacturer=scanstation\nA: product=scanstation head controller\nA: serial=" + spec.serial +
      "\nA: dev=189:" + std::to_string(minor) + "\nH: descriptors=" + hex(descriptors()) + "\n";
  GError* error = nullptr;
  if (!umockdev_testbed_add_from_string(testbed, description.c_str(), &error)) {
    const std::string message = error ? error->message : "unknown error";
    g_clear_error(&error);
    return fail(ErrorCode::InvalidInput, "emulated head controller " + spec.serial + ": " + message);
  }
  return "/sys" + syspath;
}

struct EmulatedHeadController::Model {
  // A submitted URB, kept until it is reaped.
  struct Urb {
    UMockdevIoctlData* urb = nullptr;     // owned reference
    UMockdevIoctlData* buffer = nullptr;  // owned reference
    int status = 0;
    Bytes reply;  // bytes for the data stage of an IN transfer
  };

  UMockdevTestbed* testbed = nullptr;
  HeadControllerSpec spec;
  std::string syspath;
  std::string node;
  UMockdevIoctlBase* handler = nullptr;
  const std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

  mutable std::mutex mutex;
  std::vector<Request> requests;
  std::vector<ProjectorState> history;
  Exposure exposure;
  int intensity = 0;
  int pattern = 0;
  std::uint16_t faults = 0;
  double temperature = 31.5;
  std::uint8_t sequence = 0;
  bool answering = true;
  bool unplugged = false;
  std::deque<Urb> completed;        // ready to be reaped
  std::deque<Urb> heldControl;      // received while not answering
  std::deque<Urb> waitingReports;   // EP 0x81 URBs waiting for a report
  std::deque<Bytes> reports;        // reports waiting for an EP 0x81 URB

  std::chrono::microseconds now() const {
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start);
  }

  Bytes statusReport() {
    Bytes bytes(16, 0);
    bytes[0] = 0x53;
    bytes[1] = sequence++;
    put16(bytes, 2, static_cast<std::uint16_t>(static_cast<std::int16_t>(temperature * 100.0 + (temperature < 0 ? -0.5 : 0.5))));
    put16(bytes, 4, faults);
    put16(bytes, 6, static_cast<unsigned>(pattern));
    put16(bytes, 8, static_cast<unsigned>(intensity));
    put16(bytes, 10, 0);  // no trigger edges reach an emulated controller
    return bytes;
  }

  Bytes identity() const {
    Bytes bytes(32, 0);
    bytes[0] = static_cast<std::uint8_t>(spec.protocolVersion);
    bytes[1] = 1;
    bytes[2] = 0;
    bytes[4] = 0x1F;  // every capability
    put16(bytes, 8, static_cast<unsigned>(spec.patternCount));
    put16(bytes, 10, static_cast<unsigned>(spec.projectorWidth));
    put16(bytes, 12, static_cast<unsigned>(spec.projectorHeight));
    for (std::size_t i = 0; i < spec.serial.size() && i < 16; ++i) bytes[16 + i] = static_cast<std::uint8_t>(spec.serial[i]);
    return bytes;
  }

  // The state changed: record it and queue a report (the caller holds the mutex).
  void changed() {
    history.push_back({now(), intensity, pattern});
    queueReport();
  }

  void queueReport() {
    reports.push_back(statusReport());
    queueReportsIntoWaiting();
  }

  // The controller's answer to one control request: its status (0 or -EPIPE) and data.
  std::pair<int, Bytes> answer(std::uint8_t type, std::uint8_t request, std::uint16_t value, std::uint16_t index) {
    constexpr int kStall = -EPIPE;
    if (type == 0x80 && request == 0x06) {  // GET_DESCRIPTOR
      if ((value >> 8) != 0x03) return {kStall, {}};
      switch (value & 0xFF) {
        case 0: return {0, {0x04, 0x03, 0x09, 0x04}};  // English (US)
        case 1: return {0, stringDescriptor("scanstation")};
        case 2: return {0, stringDescriptor("scanstation head controller")};
        case 3: return {0, stringDescriptor(spec.serial)};
        default: return {kStall, {}};
      }
    }
    if (type == 0xC0 && request == 0x01) return {0, identity()};
    if (type == 0xC0 && request == 0x05) return {0, statusReport()};
    if (type != 0x40) return {kStall, {}};
    switch (request) {
      case 0x02:
        if (value >= spec.patternCount) return {kStall, {}};
        pattern = value;
        changed();
        return {0, {}};
      case 0x03:
        if (value > 1000) return {kStall, {}};
        intensity = value;
        changed();
        return {0, {}};
      case 0x04:
        if (value == 0 || index > 10000) return {kStall, {}};
        exposure = {value, index};
        return {0, {}};
      case 0x06:
        faults = static_cast<std::uint16_t>(faults & ~value);
        queueReport();
        return {0, {}};
      default: return {kStall, {}};
    }
  }

  void submit(Urb urb) {
    const auto* header = reinterpret_cast<const usbdevfs_urb*>(urb.urb->data);
    if (header->type == kUrbTypeInterrupt && header->endpoint == 0x81) {
      waitingReports.push_back(std::move(urb));
      queueReportsIntoWaiting();
      return;
    }
    if (header->type != kUrbTypeControl || urb.buffer->data_len < 8) {
      urb.status = -EPIPE;
      completed.push_back(std::move(urb));
      return;
    }
    const std::uint8_t* setup = urb.buffer->data;
    Request received{now(), setup[0], setup[1], static_cast<std::uint16_t>(setup[2] | (setup[3] << 8)),
                     static_cast<std::uint16_t>(setup[4] | (setup[5] << 8)),
                     static_cast<std::uint16_t>(setup[6] | (setup[7] << 8)), false, answering};
    if (!answering) {
      requests.push_back(received);
      heldControl.push_back(std::move(urb));
      return;
    }
    auto [status, reply] = answer(received.requestType, received.request, received.value, received.index);
    received.stalled = status != 0;
    requests.push_back(received);
    urb.status = status;
    if (reply.size() > received.length) reply.resize(received.length);
    urb.reply = std::move(reply);
    completed.push_back(std::move(urb));
  }

  void queueReportsIntoWaiting() {
    while (!reports.empty() && !waitingReports.empty()) {
      Urb urb = std::move(waitingReports.front());
      waitingReports.pop_front();
      urb.reply = std::move(reports.front());
      reports.pop_front();
      completed.push_back(std::move(urb));
    }
  }

  // Writes the outcome into the client's URB and buffer; the reap ioctl carries them back.
  static void finish(Urb& urb) {
    const auto* header = reinterpret_cast<const usbdevfs_urb*>(urb.urb->data);
    const std::size_t dataOffset = header->type == kUrbTypeControl ? 8 : 0;
    if (!urb.reply.empty())
      umockdev_ioctl_data_update(urb.buffer, dataOffset, urb.reply.data(), static_cast<gint>(urb.reply.size()));
    const int actual = static_cast<int>(urb.reply.size());
    umockdev_ioctl_data_update(urb.urb, offsetof(usbdevfs_urb, status),
                               reinterpret_cast<guint8*>(const_cast<int*>(&urb.status)), sizeof(int));
    umockdev_ioctl_data_update(urb.urb, offsetof(usbdevfs_urb, actual_length),
                               reinterpret_cast<guint8*>(const_cast<int*>(&actual)), sizeof(int));
  }

  static void release(Urb& urb) {
    g_object_unref(urb.buffer);
    g_object_unref(urb.urb);
  }

  // Moves the URB the host gave up on to the reapable ones, as cancelled.
  bool discard(gulong clientAddress) {
    for (auto* queue : {&heldControl, &waitingReports}) {
      for (auto it = queue->begin(); it != queue->end(); ++it) {
        if (it->urb->client_addr != clientAddress) continue;
        Urb urb = std::move(*it);
        queue->erase(it);
        urb.status = -ENOENT;
        urb.reply.clear();
        completed.push_back(std::move(urb));
        return true;
      }
    }
    return false;
  }

  gboolean handle(UMockdevIoctlClient* client) {
    const gulong request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
    std::lock_guard lock(mutex);
    if (request == USBDEVFS_REAPURB || request == USBDEVFS_REAPURBNDELAY) {
      if (completed.empty()) {
        umockdev_ioctl_client_complete(client, -1, unplugged ? ENODEV : EAGAIN);
        return TRUE;
      }
      Urb urb = std::move(completed.front());
      completed.pop_front();
      finish(urb);
      UMockdevIoctlData* pointer = umockdev_ioctl_data_resolve(arg, 0, sizeof(void*), nullptr);
      umockdev_ioctl_data_set_ptr(pointer, 0, urb.urb);
      g_object_unref(pointer);
      release(urb);
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    }
    if (unplugged) {
      umockdev_ioctl_client_complete(client, -1, ENODEV);
      return TRUE;
    }
    switch (request) {
      case USBDEVFS_GET_CAPABILITIES: {
        UMockdevIoctlData* caps = umockdev_ioctl_data_resolve(arg, 0, sizeof(std::uint32_t), nullptr);
        std::uint32_t value = USBDEVFS_CAP_NO_PACKET_SIZE_LIM | USBDEVFS_CAP_ZERO_PACKET;
        umockdev_ioctl_data_update(caps, 0, reinterpret_cast<guint8*>(&value), sizeof value);
        g_object_unref(caps);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      case USBDEVFS_CLAIMINTERFACE:
      case USBDEVFS_RELEASEINTERFACE:
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      case USBDEVFS_SUBMITURB: {
        Urb urb;
        urb.urb = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), nullptr);
        const auto* header = reinterpret_cast<const usbdevfs_urb*>(urb.urb->data);
        urb.buffer = umockdev_ioctl_data_resolve(urb.urb, offsetof(usbdevfs_urb, buffer),
                                                 static_cast<gsize>(header->buffer_length), nullptr);
        submit(std::move(urb));
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      case USBDEVFS_DISCARDURB: {
        gulong address = 0;
        std::memcpy(&address, arg->data, sizeof address);
        const bool found = discard(address);
        umockdev_ioctl_client_complete(client, found ? 0 : -1, found ? 0 : EINVAL);
        return TRUE;
      }
      default:
        umockdev_ioctl_client_complete(client, -1, ENOTTY);
        return TRUE;
    }
  }

  static gboolean onIoctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer self) {
    return static_cast<Model*>(self)->handle(client);
  }
};

Result<std::unique_ptr<EmulatedHeadController>> EmulatedHeadController::add(UMockdevTestbed* testbed,
                                                                    const HeadControllerSpec& spec) {
  auto model = std::make_unique<Model>();
  model->testbed = testbed;
  model->spec = spec;
  auto syspath = addHeadControllerDevice(testbed, spec);
  if (!syspath) return fail(syspath.error());
  model->syspath = *syspath;
  model->node = deviceNode(spec);
  model->history.push_back({model->now(), 0, 0});
  model->handler = umockdev_ioctl_base_new();
  g_signal_connect(model->handler, "handle-ioctl", G_CALLBACK(&Model::onIoctl), model.get());
  GError* error = nullptr;
  if (!umockdev_testbed_attach_ioctl(testbed, model->node.c_str(), model->handler, &error)) {
    const std::string message = error ? error->message : "unknown error";
    g_clear_error(&error);
    g_object_unref(model->handler);
    return fail(ErrorCode::InvalidInput, "emulated head controller " + spec.serial + ": cannot attach to " +
                                             model->node + ": " + message);
  }
  return std::unique_ptr<EmulatedHeadController>(new EmulatedHeadController(std::move(model)));
}

EmulatedHeadController::EmulatedHeadController(std::unique_ptr<Model> model) : model_(std::move(model)) {}

EmulatedHeadController::~EmulatedHeadController() {
  umockdev_testbed_detach_ioctl(model_->testbed, model_->node.c_str(), nullptr);
  std::lock_guard lock(model_->mutex);
  for (auto* queue : {&model_->completed, &model_->heldControl, &model_->waitingReports})
    for (auto& urb : *queue) Model::release(urb);
  g_object_unref(model_->handler);
}

const HeadControllerSpec& EmulatedHeadController::spec() const { return model_->spec; }
const std::string& EmulatedHeadController::syspath() const { return model_->syspath; }

std::vector<EmulatedHeadController::Request> EmulatedHeadController::requests() const {
  std::lock_guard lock(model_->mutex);
  return model_->requests;
}

std::vector<EmulatedHeadController::Request> EmulatedHeadController::protocolRequests() const {
  std::vector<Request> vendor;
  for (const Request& request : requests())
    if ((request.requestType & 0x60) == 0x40) vendor.push_back(request);
  return vendor;
}

EmulatedHeadController::ProjectorState EmulatedHeadController::projector() const {
  std::lock_guard lock(model_->mutex);
  return model_->history.back();
}

std::vector<EmulatedHeadController::ProjectorState> EmulatedHeadController::projectorHistory() const {
  std::lock_guard lock(model_->mutex);
  return model_->history;
}

EmulatedHeadController::Exposure EmulatedHeadController::exposure() const {
  std::lock_guard lock(model_->mutex);
  return model_->exposure;
}

void EmulatedHeadController::setTemperature(double celsius) {
  std::lock_guard lock(model_->mutex);
  model_->temperature = celsius;
}

void EmulatedHeadController::setFaults(std::uint16_t faults) {
  std::lock_guard lock(model_->mutex);
  model_->faults = faults;
  model_->queueReport();
}

void EmulatedHeadController::sendStatusReport() {
  std::lock_guard lock(model_->mutex);
  model_->queueReport();
}

void EmulatedHeadController::setAnswering(bool answering) {
  std::lock_guard lock(model_->mutex);
  model_->answering = answering;
}

void EmulatedHeadController::unplug() {
  {
    std::lock_guard lock(model_->mutex);
    model_->unplugged = true;
    // What the kernel does to the URBs of a device that is gone.
    for (auto* queue : {&model_->heldControl, &model_->waitingReports}) {
      for (auto& urb : *queue) {
        urb.status = -ESHUTDOWN;
        urb.reply.clear();
        model_->completed.push_back(std::move(urb));
      }
      queue->clear();
    }
    model_->reports.clear();
    model_->intensity = 0;
    model_->history.push_back({model_->now(), 0, model_->pattern});
  }
  umockdev_testbed_uevent(model_->testbed, model_->syspath.c_str(), "remove");
}

void EmulatedHeadController::replug() {
  {
    std::lock_guard lock(model_->mutex);
    model_->unplugged = false;
    model_->answering = true;
    model_->intensity = 0;
    model_->pattern = 0;
    model_->faults = 0;
    model_->exposure = {};
    model_->history.push_back({model_->now(), 0, 0});
  }
  umockdev_testbed_uevent(model_->testbed, model_->syspath.c_str(), "add");
}

}  // namespace scanstation::emulated
