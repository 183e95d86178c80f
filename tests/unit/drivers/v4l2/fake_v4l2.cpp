#include "fake_v4l2.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace scanstation::testing {
namespace {

constexpr std::uint32_t kPage = 4096;

std::uint32_t bytesPerPixel(std::uint32_t fourcc) { return fourcc == V4L2_PIX_FMT_GREY ? 1 : 2; }

void copyName(std::uint8_t* target, std::size_t size, const std::string& text) {
  std::memset(target, 0, size);
  std::memcpy(target, text.data(), std::min(size - 1, text.size()));
}

}  // namespace

std::size_t FakeV4l2Device::count(BufferState state) const { return std::ranges::count(buffers, state); }

FakeControl* FakeV4l2Device::control(std::uint32_t id) {
  const auto found = std::ranges::find(controls, id, &FakeControl::id);
  return found == controls.end() ? nullptr : &*found;
}

bool FakeV4l2Device::frameReady() const { return !dqbufErrors.empty() || (!frames.empty() && !queue_.empty()); }

short FakeV4l2Device::poll(short events) {
  if (!pollAnswers.empty()) {
    const short answer = pollAnswers.front();
    pollAnswers.pop_front();
    return answer;
  }
  if (!streaming) return POLLERR;
  return (pollAlwaysReady || frameReady()) ? static_cast<short>(events & POLLIN) : short{0};
}

int FakeV4l2Device::setFormat(v4l2_format& request) {
  if (!buffers.empty()) return EBUSY;
  v4l2_pix_format& pix = request.fmt.pix;
  if (std::ranges::find(formats, pix.pixelformat) == formats.end()) pix.pixelformat = formats.front();
  if (answeredSize) std::tie(pix.width, pix.height) = *answeredSize;
  pix.bytesperline = pix.width * bytesPerPixel(pix.pixelformat) + rowPadding;
  pix.sizeimage = answeredSizeImage.value_or(pix.bytesperline * pix.height);
  pix.field = V4L2_FIELD_NONE;
  format = pix;
  return 0;
}

int FakeV4l2Device::queryControl(v4l2_queryctrl& query) const {
  const FakeControl* found = nullptr;
  if (query.id & V4L2_CTRL_FLAG_NEXT_CTRL) {
    const std::uint32_t after = query.id & ~V4L2_CTRL_FLAG_NEXT_CTRL;
    for (const auto& candidate : controls)
      if (candidate.id > after && (!found || candidate.id < found->id)) found = &candidate;
  } else {
    const auto exact = std::ranges::find(controls, query.id, &FakeControl::id);
    if (exact != controls.end()) found = &*exact;
  }
  if (!found) return EINVAL;
  query = v4l2_queryctrl{};
  query.id = found->id;
  query.type = V4L2_CTRL_TYPE_INTEGER;
  copyName(query.name, sizeof(query.name), found->name);
  query.minimum = found->minimum;
  query.maximum = found->maximum;
  query.step = found->step;
  return 0;
}

int FakeV4l2Device::dequeue(v4l2_buffer& buffer) {
  ++dqbufCalls;
  if (!streaming) return EINVAL;
  if (!dqbufErrors.empty()) {
    const int error = dqbufErrors.front();
    dqbufErrors.pop_front();
    return error;
  }
  if (frames.empty() || queue_.empty()) return EAGAIN;
  const FakeFrame frame = std::move(frames.front());
  frames.pop_front();
  const std::uint32_t index = queue_.front();
  queue_.pop_front();
  auto& memory = memory_[index];
  std::copy_n(frame.bytes.begin(), std::min(frame.bytes.size(), memory.size()), memory.begin());
  buffers[index] = BufferState::Dequeued;
  buffer.index = index;
  buffer.bytesused = frame.bytesUsed.value_or(static_cast<std::uint32_t>(frame.bytes.size()));
  buffer.flags = frame.flags;
  buffer.sequence = sequence_++;
  buffer.timestamp.tv_sec = frame.timestamp.count() / 1'000'000;
  buffer.timestamp.tv_usec = frame.timestamp.count() % 1'000'000;
  return 0;
}

int FakeV4l2Device::ioctl(unsigned long request, void* argument) {
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto& answer = *static_cast<v4l2_capability*>(argument);
      answer = v4l2_capability{};
      copyName(answer.driver, sizeof(answer.driver), "fake");
      copyName(answer.card, sizeof(answer.card), card);
      copyName(answer.bus_info, sizeof(answer.bus_info), busInfo);
      answer.capabilities = capabilities | V4L2_CAP_DEVICE_CAPS;
      answer.device_caps = capabilities;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto& description = *static_cast<v4l2_fmtdesc*>(argument);
      if (description.index >= formats.size()) return EINVAL;
      description.pixelformat = formats[description.index];
      return 0;
    }
    case VIDIOC_S_FMT:
      return setFormat(*static_cast<v4l2_format*>(argument));
    case VIDIOC_QUERYCTRL:
      return queryControl(*static_cast<v4l2_queryctrl*>(argument));
    case VIDIOC_S_CTRL: {
      auto& setting = *static_cast<v4l2_control*>(argument);
      FakeControl* target = control(setting.id);
      if (!target) return EINVAL;
      if (target->refuseWith) return target->refuseWith;
      if (setting.value < target->minimum || setting.value > target->maximum) return ERANGE;
      target->value = setting.value;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto& ask = *static_cast<v4l2_requestbuffers*>(argument);
      if (streaming || mappings > 0) return EBUSY;
      const std::uint32_t count = std::min(ask.count, maxBuffers);
      buffers.assign(count, BufferState::Free);
      memory_.assign(count, std::vector<std::uint8_t>(format.sizeimage));
      queue_.clear();
      ask.count = count;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto& buffer = *static_cast<v4l2_buffer*>(argument);
      if (buffer.index >= buffers.size()) return EINVAL;
      buffer.length = format.sizeimage;
      buffer.m.offset = buffer.index * kPage;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto& buffer = *static_cast<v4l2_buffer*>(argument);
      if (buffer.index >= buffers.size() || buffers[buffer.index] == BufferState::Queued) return EINVAL;
      buffers[buffer.index] = BufferState::Queued;
      queue_.push_back(buffer.index);
      return 0;
    }
    case VIDIOC_DQBUF:
      return dequeue(*static_cast<v4l2_buffer*>(argument));
    case VIDIOC_STREAMON:
      if (buffers.empty()) return EINVAL;
      streaming = true;
      ++streamOns;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming = false;
      std::ranges::fill(buffers, BufferState::Free);
      queue_.clear();
      return 0;
    default:
      return ENOTTY;
  }
}

FakeV4l2Device& FakeV4l2Io::addDevice(const std::string& node) {
  auto& device = devices_[node];
  device = std::make_unique<FakeV4l2Device>();
  return *device;
}

void FakeV4l2Io::addLink(const std::string& link, const std::string& node) { links_[link] = node; }

FakeV4l2Device* FakeV4l2Io::deviceOf(int fd) {
  const auto found = open_.find(fd);
  return found == open_.end() ? nullptr : found->second;
}

SysResult<int> FakeV4l2Io::open(const std::string& path) {
  if (const auto error = openErrors.find(path); error != openErrors.end()) return std::unexpected(error->second);
  const auto target = links_.contains(path) ? links_.at(path) : path;
  const auto device = devices_.find(target);
  if (device == devices_.end()) return std::unexpected(ENOENT);
  open_[nextFd_] = device->second.get();
  return nextFd_++;
}

void FakeV4l2Io::close(int fd) { open_.erase(fd); }

SysResult<int> FakeV4l2Io::ioctl(int fd, unsigned long request, void* argument) {
  FakeV4l2Device* device = deviceOf(fd);
  if (!device) return std::unexpected(EBADF);
  if (device->gone_) ++device->callsAfterGone;
  if (device->unplugged) {
    device->gone_ = true;
    return std::unexpected(ENODEV);
  }
  const int error = device->ioctl(request, argument);
  if (error == ENODEV) device->gone_ = true;
  if (error) return std::unexpected(error);
  return 0;
}

SysResult<void*> FakeV4l2Io::mmap(int fd, std::size_t length, std::int64_t offset) {
  FakeV4l2Device* device = deviceOf(fd);
  if (!device) return std::unexpected(EBADF);
  if (device->gone_) ++device->callsAfterGone;
  const auto index = static_cast<std::size_t>(offset / kPage);
  if (offset % kPage || index >= device->memory_.size() || length > device->memory_[index].size())
    return std::unexpected(EINVAL);
  void* address = device->memory_[index].data();
  mapped_[address] = device;
  ++device->mappings;
  return address;
}

void FakeV4l2Io::munmap(void* address, std::size_t) {
  const auto found = mapped_.find(address);
  if (found == mapped_.end()) return;
  --found->second->mappings;
  mapped_.erase(found);
}

SysResult<short> FakeV4l2Io::poll(int fd, short events, Microseconds timeout) {
  if (onPoll) onPoll();
  FakeV4l2Device* device = deviceOf(fd);
  if (!device) return std::unexpected(EBADF);
  if (device->gone_) ++device->callsAfterGone;
  if (device->unplugged) return static_cast<short>(POLLERR | POLLHUP);
  const short revents = device->poll(events);
  if (revents == 0) clock_.advance(timeout);
  return revents;
}

std::vector<std::string> FakeV4l2Io::listDirectory(const std::string& path) {
  std::vector<std::string> names;
  const std::string prefix = path + "/";
  auto addUnder = [&](const std::string& entry) {
    if (entry.starts_with(prefix) && entry.find('/', prefix.size()) == std::string::npos)
      names.push_back(entry.substr(prefix.size()));
  };
  for (const auto& [node, device] : devices_) addUnder(node);
  for (const auto& [link, node] : links_) addUnder(link);
  return names;
}

SysResult<std::string> FakeV4l2Io::realPath(const std::string& path) {
  if (links_.contains(path)) return links_.at(path);
  if (devices_.contains(path)) return path;
  return std::unexpected(ENOENT);
}

std::vector<std::uint8_t> frameBytes(std::uint32_t fourcc, int width, int height, std::uint32_t padding,
                                     const std::function<std::uint8_t(int, int)>& pixel) {
  std::vector<std::uint8_t> bytes;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::uint8_t value = pixel(x, y);
      if (fourcc == V4L2_PIX_FMT_GREY) bytes.push_back(value);
      if (fourcc == V4L2_PIX_FMT_Y16) {
        bytes.push_back(static_cast<std::uint8_t>(0x5A ^ x));  // the low byte, which the driver drops
        bytes.push_back(value);
      }
      if (fourcc == V4L2_PIX_FMT_YUYV) {
        bytes.push_back(value);
        bytes.push_back(static_cast<std::uint8_t>(x % 2 ? 0x30 : 0xC0));  // U or V, which the driver drops
      }
    }
    bytes.insert(bytes.end(), padding, 0xEE);
  }
  return bytes;
}

}  // namespace scanstation::testing
