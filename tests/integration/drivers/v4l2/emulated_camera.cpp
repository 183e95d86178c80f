#include "emulated_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace scanstation::testing {

struct EmulatedCamera::Control {
  std::uint32_t id;
  std::string name;
  std::int32_t minimum, maximum, value;
};

struct EmulatedCamera::Buffer {
  bool queued = false;
};

namespace {

constexpr std::size_t kPage = 4096;
constexpr std::uint32_t kMaxBuffers = 8;

std::uint32_t fourccOf(const std::string& name) {
  std::uint32_t code = 0;
  for (std::size_t i = 0; i < 4; ++i)
    code |= static_cast<std::uint32_t>(static_cast<unsigned char>(i < name.size() ? name[i] : ' ')) << (8 * i);
  return code;
}

std::string nameOf(std::uint32_t fourcc) {
  std::string name;
  for (int shift = 0; shift < 32; shift += 8) name += static_cast<char>((fourcc >> shift) & 0xff);
  return name;
}

std::uint32_t bytesPerPixel(std::uint32_t fourcc) { return fourcc == V4L2_PIX_FMT_GREY ? 1 : 2; }

void copyText(std::uint8_t* target, std::size_t size, const std::string& text) {
  std::memset(target, 0, size);
  std::memcpy(target, text.data(), std::min(size - 1, text.size()));
}

// One frame as the device would send it: GREY as is, Y16 with the grey in its high byte
// (and a low byte the client must drop), YUYV with grey luma and neutral chroma.
std::vector<std::uint8_t> encode(const GrayImage& image, std::uint32_t fourcc) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(image.pixels.size() * bytesPerPixel(fourcc));
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const std::uint8_t value = image.pixels[i];
    if (fourcc == V4L2_PIX_FMT_GREY) {
      bytes.push_back(value);
    } else if (fourcc == V4L2_PIX_FMT_Y16) {
      bytes.push_back(static_cast<std::uint8_t>(i * 7));
      bytes.push_back(value);
    } else {
      bytes.push_back(value);
      bytes.push_back(0x80);
    }
  }
  return bytes;
}

}  // namespace

EmulatedCamera::EmulatedCamera(UMockdevTestbed* testbed, EmulatedCameraSpec spec)
    : testbed_(testbed), spec_(std::move(spec)) {
  controls_ = {
      {V4L2_CID_EXPOSURE_AUTO, "Auto Exposure", 0, 3, V4L2_EXPOSURE_APERTURE_PRIORITY},
      {V4L2_CID_EXPOSURE_ABSOLUTE, "Exposure Time, Absolute", 1, 10000, 156},
      {V4L2_CID_GAIN, "Gain", 0, 255, 32},
  };
  if (spec_.triggerControl) controls_.push_back({kTriggerModeId, "Trigger Mode", 0, 1, 0});
}

Result<std::unique_ptr<EmulatedCamera>> EmulatedCamera::attach(UMockdevTestbed* testbed, EmulatedCameraSpec spec) {
  std::unique_ptr<EmulatedCamera> camera(new EmulatedCamera(testbed, std::move(spec)));
  const EmulatedCameraSpec& s = camera->spec_;
  const std::string port = "1-" + std::to_string(s.index + 1);
  const std::string node = "video" + std::to_string(s.index);
  std::string description = "P: /devices/pci0000:00/0000:00:14.0/usb1/" + port + "/" + port + ":1.0/video4linux/" +
                            node + "\nN: " + node + "=00\n";
  if (!s.serial.empty()) description += "S: " + camera->byIdPath().substr(5) + "\n";
  description += "S: v4l/by-path/pci-0000:00:14.0-usb-0:" + std::to_string(s.index + 1) + ":1.0-video-index0\n";
  description += "E: DEVNAME=/dev/" + node +
                 "\nE: SUBSYSTEM=video4linux\nE: MAJOR=81\nE: MINOR=" + std::to_string(s.index) +
                 "\nA: dev=81:" + std::to_string(s.index) + "\nA: name=" + s.card + "\n";
  GError* error = nullptr;
  if (!umockdev_testbed_add_from_string(testbed, description.c_str(), &error)) {
    std::string message = "emulated camera " + node + ": " + (error ? error->message : "cannot add the device");
    g_clear_error(&error);
    return fail(ErrorCode::Io, message);
  }
  gchar* root = umockdev_testbed_get_root_dir(testbed);
  camera->backingFile_ = std::string(root) + "/dev/" + node;
  g_free(root);
  camera->handler_ = UMOCKDEV_IOCTL_BASE(g_object_new(UMOCKDEV_TYPE_IOCTL_BASE, nullptr));
  g_signal_connect(camera->handler_, "handle-ioctl", G_CALLBACK(&EmulatedCamera::onIoctl), camera.get());
  if (!umockdev_testbed_attach_ioctl(testbed, camera->nodePath().c_str(), camera->handler_, &error)) {
    std::string message = "emulated camera " + node + ": " + (error ? error->message : "cannot attach the handler");
    g_clear_error(&error);
    return fail(ErrorCode::Io, message);
  }
  return camera;
}

EmulatedCamera::~EmulatedCamera() {
  if (handler_) {
    umockdev_testbed_detach_ioctl(testbed_, nodePath().c_str(), nullptr);
    g_object_unref(handler_);
  }
  if (backingFd_ >= 0) ::close(backingFd_);
}

std::string EmulatedCamera::nodePath() const { return "/dev/video" + std::to_string(spec_.index); }

std::string EmulatedCamera::byIdPath() const {
  return "/dev/v4l/by-id/usb-" + spec_.vendor + "_" + spec_.product + "_" + spec_.serial + "-video-index0";
}

void EmulatedCamera::setFrameSource(FrameSource source) {
  std::lock_guard lock(mutex_);
  source_ = std::move(source);
}

void EmulatedCamera::connectTrigger(TriggerEdges edges) {
  std::lock_guard lock(mutex_);
  triggerEdges_ = std::move(edges);
}

void EmulatedCamera::queueFrames(std::vector<GrayImage> frames) {
  std::lock_guard lock(mutex_);
  for (auto& frame : frames) queued_.push_back(std::move(frame));
}

void EmulatedCamera::stopDelivering(bool stopped) {
  std::lock_guard lock(mutex_);
  stopped_ = stopped;
}

void EmulatedCamera::failDequeuesWithEio(int count) {
  std::lock_guard lock(mutex_);
  eioLeft_ = count;
}

void EmulatedCamera::unplug() {
  std::lock_guard lock(mutex_);
  unplugged_ = true;
}

std::uint32_t EmulatedCamera::framesDelivered() const {
  std::lock_guard lock(mutex_);
  return delivered_;
}

bool EmulatedCamera::streaming() const {
  std::lock_guard lock(mutex_);
  return streaming_;
}

std::string EmulatedCamera::negotiatedFormat() const {
  std::lock_guard lock(mutex_);
  if (fourcc_ == 0) return {};
  return nameOf(fourcc_) + " " + std::to_string(width_) + "x" + std::to_string(height_);
}

std::optional<std::int32_t> EmulatedCamera::control(std::uint32_t id) const {
  std::lock_guard lock(mutex_);
  for (const auto& c : controls_)
    if (c.id == id) return c.value;
  return std::nullopt;
}

int EmulatedCamera::onIoctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, void* self) {
  auto* camera = static_cast<EmulatedCamera*>(self);
  const unsigned long request = umockdev_ioctl_client_get_request(client);
  // The argument arrives as the client's pointer: resolving it fetches the client's struct,
  // which umockdev writes back when the ioctl completes.
  GError* error = nullptr;
  UMockdevIoctlData* argument =
      umockdev_ioctl_data_resolve(umockdev_ioctl_client_get_arg(client), 0, _IOC_SIZE(request), &error);
  if (argument == nullptr) {
    g_clear_error(&error);
    umockdev_ioctl_client_complete(client, -1, EFAULT);
    return TRUE;
  }
  const int errnum = camera->answer(request, argument->data);
  umockdev_ioctl_client_complete(client, errnum ? -1 : 0, errnum);
  return TRUE;
}

bool EmulatedCamera::triggered() const {
  if (!triggerEdges_) return true;
  const auto mode = std::ranges::find(controls_, kTriggerModeId, &Control::id);
  if (mode == controls_.end() || mode->value == 0) return true;
  return triggerEdges_() - edgesAtStreamOn_ > sequence_;
}

std::optional<GrayImage> EmulatedCamera::nextFrame() {
  if (!queued_.empty()) {
    GrayImage frame = std::move(queued_.front());
    queued_.pop_front();
    return frame;
  }
  if (source_) return source_(sequence_);
  return std::nullopt;
}

int EmulatedCamera::requestBuffers(void* argument) {
  auto& request = *static_cast<v4l2_requestbuffers*>(argument);
  if (request.memory != V4L2_MEMORY_MMAP || request.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
  if (streaming_) return EBUSY;
  const std::uint32_t count = std::min(request.count, kMaxBuffers);
  buffers_.assign(count, Buffer{});
  queue_.clear();
  request.count = count;
  if (backingFd_ < 0) backingFd_ = ::open(backingFile_.c_str(), O_RDWR | O_CLOEXEC);
  if (backingFd_ < 0) return EIO;
  // Not truncate(2) on /dev/videoK: the preload does not redirect it; the real file is ours.
  const std::size_t stride =
      (static_cast<std::size_t>(width_) * height_ * bytesPerPixel(fourcc_) + kPage - 1) / kPage * kPage;
  if (::ftruncate(backingFd_, static_cast<off_t>(std::max<std::size_t>(count * stride, 1))) != 0) return EIO;
  return 0;
}

int EmulatedCamera::dequeue(void* argument) {
  auto& buffer = *static_cast<v4l2_buffer*>(argument);
  if (!streaming_) return EINVAL;
  if (eioLeft_ > 0) {
    --eioLeft_;
    return EIO;
  }
  const Microseconds now = SteadyClock().now();
  if (stopped_ || queue_.empty() || now < nextDue_ || !triggered()) return EAGAIN;
  auto frame = nextFrame();
  if (!frame) return EAGAIN;
  const std::uint32_t index = queue_.front();
  queue_.pop_front();
  buffers_[index].queued = false;
  const std::size_t size = static_cast<std::size_t>(width_) * height_ * bytesPerPixel(fourcc_);
  const std::size_t stride = (size + kPage - 1) / kPage * kPage;
  const bool fits = frame->width == width_ && frame->height == height_;
  if (fits) {
    const auto bytes = encode(*frame, fourcc_);
    if (::pwrite(backingFd_, bytes.data(), bytes.size(), static_cast<off_t>(index * stride)) !=
        static_cast<ssize_t>(bytes.size()))
      return EIO;
  }
  buffer = v4l2_buffer{};
  buffer.index = index;
  buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer.memory = V4L2_MEMORY_MMAP;
  buffer.bytesused = static_cast<std::uint32_t>(size);
  buffer.length = static_cast<std::uint32_t>(size);
  buffer.m.offset = static_cast<std::uint32_t>(index * stride);
  buffer.field = V4L2_FIELD_NONE;
  buffer.flags = V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_DONE | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC |
                 (fits ? 0u : static_cast<std::uint32_t>(V4L2_BUF_FLAG_ERROR));
  buffer.sequence = sequence_++;
  buffer.timestamp.tv_sec = now.count() / 1'000'000;
  buffer.timestamp.tv_usec = now.count() % 1'000'000;
  ++delivered_;
  nextDue_ = now + spec_.frameInterval;
  return 0;
}

int EmulatedCamera::answer(unsigned long request, void* argument) {
  std::lock_guard lock(mutex_);
  if (unplugged_) return ENODEV;
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto& caps = *static_cast<v4l2_capability*>(argument);
      caps = v4l2_capability{};
      copyText(caps.driver, sizeof(caps.driver), "uvcvideo");
      copyText(caps.card, sizeof(caps.card), spec_.card);
      copyText(caps.bus_info, sizeof(caps.bus_info), "usb-0000:00:14.0-" + std::to_string(spec_.index + 1));
      caps.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      caps.capabilities = caps.device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto& description = *static_cast<v4l2_fmtdesc*>(argument);
      if (description.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || description.index >= spec_.formats.size()) return EINVAL;
      description.pixelformat = fourccOf(spec_.formats[description.index]);
      copyText(description.description, sizeof(description.description), spec_.formats[description.index]);
      return 0;
    }
    case VIDIOC_G_FMT:
    case VIDIOC_S_FMT: {
      auto& format = *static_cast<v4l2_format*>(argument);
      if (format.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
      if (request == VIDIOC_S_FMT) {
        if (!buffers_.empty()) return EBUSY;
        const std::uint32_t asked = format.fmt.pix.pixelformat;
        const bool offered = std::ranges::any_of(spec_.formats, [&](const auto& f) { return fourccOf(f) == asked; });
        fourcc_ = offered ? asked : fourccOf(spec_.formats.front());
        const std::pair<int, int> size{static_cast<int>(format.fmt.pix.width), static_cast<int>(format.fmt.pix.height)};
        const bool known = spec_.sizes.empty() || std::ranges::find(spec_.sizes, size) != spec_.sizes.end();
        std::tie(width_, height_) = known ? size : spec_.sizes.front();
      }
      auto& pix = format.fmt.pix;
      pix = v4l2_pix_format{};
      pix.width = static_cast<std::uint32_t>(width_);
      pix.height = static_cast<std::uint32_t>(height_);
      pix.pixelformat = fourcc_;
      pix.field = V4L2_FIELD_NONE;
      pix.bytesperline = pix.width * bytesPerPixel(fourcc_);
      pix.sizeimage = pix.bytesperline * pix.height;
      return 0;
    }
    case VIDIOC_QUERYCTRL: {
      auto& query = *static_cast<v4l2_queryctrl*>(argument);
      const Control* found = nullptr;
      if (query.id & V4L2_CTRL_FLAG_NEXT_CTRL) {
        const std::uint32_t after = query.id & ~V4L2_CTRL_FLAG_NEXT_CTRL;
        for (const auto& c : controls_)
          if (c.id > after && (!found || c.id < found->id)) found = &c;
      } else {
        for (const auto& c : controls_)
          if (c.id == query.id) found = &c;
      }
      if (!found) return EINVAL;
      query = v4l2_queryctrl{};
      query.id = found->id;
      query.type = found->id == V4L2_CID_EXPOSURE_AUTO ? V4L2_CTRL_TYPE_MENU : V4L2_CTRL_TYPE_INTEGER;
      copyText(query.name, sizeof(query.name), found->name);
      query.minimum = found->minimum;
      query.maximum = found->maximum;
      query.step = 1;
      query.default_value = found->value;
      return 0;
    }
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL: {
      auto& setting = *static_cast<v4l2_control*>(argument);
      for (auto& c : controls_) {
        if (c.id != setting.id) continue;
        if (request == VIDIOC_G_CTRL) {
          setting.value = c.value;
          return 0;
        }
        if (setting.value < c.minimum || setting.value > c.maximum) return ERANGE;
        c.value = setting.value;
        return 0;
      }
      return EINVAL;
    }
    case VIDIOC_REQBUFS:
      return requestBuffers(argument);
    case VIDIOC_QUERYBUF: {
      auto& buffer = *static_cast<v4l2_buffer*>(argument);
      if (buffer.index >= buffers_.size()) return EINVAL;
      const std::size_t size = static_cast<std::size_t>(width_) * height_ * bytesPerPixel(fourcc_);
      buffer.length = static_cast<std::uint32_t>(size);
      buffer.m.offset = static_cast<std::uint32_t>(buffer.index * ((size + kPage - 1) / kPage * kPage));
      buffer.flags = buffers_[buffer.index].queued ? V4L2_BUF_FLAG_QUEUED : 0;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto& buffer = *static_cast<v4l2_buffer*>(argument);
      if (buffer.index >= buffers_.size() || buffers_[buffer.index].queued) return EINVAL;
      buffers_[buffer.index].queued = true;
      queue_.push_back(buffer.index);
      return 0;
    }
    case VIDIOC_DQBUF:
      return dequeue(argument);
    case VIDIOC_STREAMON:
      if (buffers_.empty()) return EINVAL;
      if (!streaming_) {
        sequence_ = 0;
        edgesAtStreamOn_ = triggerEdges_ ? triggerEdges_() : 0;
      }
      streaming_ = true;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming_ = false;
      for (auto& b : buffers_) b.queued = false;
      queue_.clear();
      return 0;
    default:
      return ENOTTY;
  }
}

}  // namespace scanstation::testing
