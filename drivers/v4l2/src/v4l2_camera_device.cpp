#include "v4l2_camera_device.hpp"

#include <linux/videodev2.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>

#include "controls.hpp"
#include "format_negotiation.hpp"

namespace scanstation {
namespace {

// The longest single poll: how soon an interrupt() is seen.
constexpr Microseconds kPollSlice{10'000};
// The pause after a DQBUF that found nothing although poll said ready (umockdev's regular-file
// node always is): short against a frame time, long enough not to spin a core.
constexpr Microseconds kRetryPause{1'000};
constexpr std::size_t kMinBuffers = 2;
constexpr std::size_t kMaxBuffers = 32;

std::string milliseconds(Microseconds t) { return std::to_string(t.count() / 1000) + " ms"; }

v4l2_buffer mmapBuffer(std::uint32_t index) {
  v4l2_buffer buffer{};
  buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer.memory = V4L2_MEMORY_MMAP;
  buffer.index = index;
  return buffer;
}

}  // namespace

V4l2CameraDevice::V4l2CameraDevice(std::shared_ptr<V4l2Io> io, int fd, CameraIdentity identity)
    : io_(std::move(io)), node_(*io_, fd, cameraName(identity.path, identity.card)), identity_(std::move(identity)) {}

V4l2CameraDevice::~V4l2CameraDevice() {
  stop();
  io_->close(node_.fd());
}

Status V4l2CameraDevice::start(const CameraSettings& settings) {
  const std::string name = "camera " + node_.name();
  if (settings.width <= 0 || settings.height <= 0)
    return fail(ErrorCode::InvalidInput, name + ": the size " + std::to_string(settings.width) + "x" +
                                             std::to_string(settings.height) + " is not a picture size");
  if (settings.exposureUs <= 0)
    return fail(ErrorCode::InvalidInput,
                name + ": exposure " + std::to_string(settings.exposureUs) + " us is not positive");
  if (settings.buffers < kMinBuffers || settings.buffers > kMaxBuffers)
    return fail(ErrorCode::InvalidInput,
                name + ": a ring of " + std::to_string(settings.buffers) + " buffers (the driver takes 2 to 32)");
  if (node_.lost()) return fail(ErrorCode::Disconnected, name + " was unplugged: open it again");
  stop();
  // A new stream starts clean: no interrupt or error left from the last.
  interrupted_ = false;
  errorsInARow_ = 0;

  auto layout = negotiateFormat(node_, settings.width, settings.height);
  if (!layout) return fail(layout.error());
  layout_ = *layout;
  if (auto set = applyControls(node_, settings); !set) return set;
  auto started = mapRing(settings.buffers);
  if (started) started = startStreaming();
  if (!started) stop();
  return started;
}

Status V4l2CameraDevice::mapRing(std::size_t count) {
  v4l2_requestbuffers request{};
  request.count = static_cast<std::uint32_t>(count);
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  if (const int error = node_.ioctl(VIDIOC_REQBUFS, &request))
    return fail(node_.failure("VIDIOC_REQBUFS " + std::to_string(count) + " mmap buffers", error));
  ringRequested_ = true;
  if (request.count < kMinBuffers || request.count > kMaxBuffers)
    return fail(ErrorCode::Device, "camera " + node_.name() + ": VIDIOC_REQBUFS gave " + std::to_string(request.count) +
                                       " buffers for the " + std::to_string(count) +
                                       " asked (the driver needs 2 to 32)");
  for (std::uint32_t index = 0; index < request.count; ++index) {
    v4l2_buffer buffer = mmapBuffer(index);
    if (const int error = node_.ioctl(VIDIOC_QUERYBUF, &buffer))
      return fail(node_.failure("VIDIOC_QUERYBUF #" + std::to_string(index), error));
    if (buffer.length < layout_.bytesNeeded())
      return fail(ErrorCode::Device, "camera " + node_.name() + ": buffer #" + std::to_string(index) + " holds " +
                                         std::to_string(buffer.length) + " bytes, a frame needs " +
                                         std::to_string(layout_.bytesNeeded()));
    const auto address = node_.mmap(buffer.length, buffer.m.offset);
    if (!address) return fail(node_.failure("mmap of buffer #" + std::to_string(index), address.error()));
    ring_.push_back({*address, buffer.length});
  }
  return {};
}

Status V4l2CameraDevice::queueBuffer(std::uint32_t index) {
  v4l2_buffer buffer = mmapBuffer(index);
  if (const int error = node_.ioctl(VIDIOC_QBUF, &buffer))
    return fail(node_.failure("VIDIOC_QBUF #" + std::to_string(index), error));
  return {};
}

Status V4l2CameraDevice::startStreaming() {
  for (std::uint32_t index = 0; index < ring_.size(); ++index)
    if (auto queued = queueBuffer(index); !queued) return queued;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (const int error = node_.ioctl(VIDIOC_STREAMON, &type)) return fail(node_.failure("VIDIOC_STREAMON", error));
  streaming_ = true;
  return {};
}

Status V4l2CameraDevice::restartAfterError(std::string_view what) {
  if (++errorsInARow_ > 1)
    return fail(ErrorCode::Io, "camera " + node_.name() + ": " + std::string(what) +
                                   " again right after restarting the stream: giving up (check its cable and the "
                                   "USB port's power)");
  // STREAMOFF takes every buffer back from the driver, queued or done, so all are queued again.
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  streaming_ = false;
  if (const int error = node_.ioctl(VIDIOC_STREAMOFF, &type))
    return fail(node_.failure("VIDIOC_STREAMOFF (restarting after " + std::string(what) + ")", error));
  return startStreaming();
}

Result<CameraFrame> V4l2CameraDevice::waitFrame(Microseconds timeout) {
  if (node_.lost()) return fail(ErrorCode::Disconnected, "camera " + node_.name() + " was unplugged: open it again");
  if (!streaming_) return fail(ErrorCode::InvalidState, "camera " + node_.name() + ": waitFrame before start");
  Clock& clock = io_->clock();
  const Microseconds deadline = clock.now() + timeout;
  for (;;) {
    if (interrupted_.exchange(false))
      return fail(ErrorCode::Aborted, "camera " + node_.name() + ": the wait for a frame was interrupted");
    const Microseconds now = clock.now();
    if (now >= deadline)
      return fail(ErrorCode::Timeout, "camera " + node_.name() + ": no frame within " + milliseconds(timeout) +
                                          " (is the trigger reaching it?)");
    const auto ready = node_.poll(POLLIN, std::min(deadline - now, kPollSlice));
    if (!ready && ready.error() == EINTR) continue;
    if (!ready) return fail(node_.failure("poll", ready.error()));
    if (*ready == 0) continue;
    if (*ready & POLLERR) {
      if (auto restarted = restartAfterError("poll reported an error (POLLERR)"); !restarted)
        return fail(restarted.error());
      continue;
    }
    v4l2_buffer buffer = mmapBuffer(0);
    const int error = node_.ioctl(VIDIOC_DQBUF, &buffer);
    if (error == 0) {
      errorsInARow_ = 0;
      return takeFrame(buffer);
    }
    if (error == EAGAIN) {
      clock.sleepUntil(std::min(deadline, clock.now() + kRetryPause));
      continue;
    }
    if (error == EIO) {
      if (auto restarted = restartAfterError("VIDIOC_DQBUF failed with EIO"); !restarted)
        return fail(restarted.error());
      continue;
    }
    return fail(node_.failure("VIDIOC_DQBUF", error));
  }
}

Result<CameraFrame> V4l2CameraDevice::takeFrame(const v4l2_buffer& buffer) {
  if (buffer.index >= ring_.size())
    return fail(ErrorCode::Device, "camera " + node_.name() + ": VIDIOC_DQBUF gave buffer #" +
                                       std::to_string(buffer.index) + " of a ring of " + std::to_string(ring_.size()));
  const std::string frameName = "camera " + node_.name() + ": frame #" + std::to_string(buffer.sequence);
  Result<CameraFrame> frame;
  if (buffer.flags & V4L2_BUF_FLAG_ERROR)
    frame = fail(ErrorCode::Corrupt, frameName + " came marked as damaged (V4L2_BUF_FLAG_ERROR)");
  else if (buffer.bytesused < layout_.bytesNeeded())
    frame = fail(ErrorCode::Corrupt, frameName + " holds " + std::to_string(buffer.bytesused) +
                                         " bytes, short of the " + std::to_string(layout_.bytesNeeded()) + " of a " +
                                         std::to_string(layout_.width) + "x" + std::to_string(layout_.height) + " " +
                                         fourccName(layout_.fourcc) + " frame");
  else
    frame = CameraFrame{toGray(layout_, static_cast<const std::uint8_t*>(ring_[buffer.index].address)),
                        std::chrono::seconds(buffer.timestamp.tv_sec) + Microseconds(buffer.timestamp.tv_usec),
                        buffer.sequence};
  if (auto requeued = queueBuffer(buffer.index); !requeued) return fail(requeued.error());
  return frame;
}

void V4l2CameraDevice::stop() {
  // Errors here change nothing for the caller: the ring is given up either way.
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (streaming_) node_.ioctl(VIDIOC_STREAMOFF, &type);
  streaming_ = false;
  for (const auto& buffer : ring_) io_->munmap(buffer.address, buffer.length);
  ring_.clear();
  if (ringRequested_) {
    v4l2_requestbuffers release{};
    release.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    release.memory = V4L2_MEMORY_MMAP;
    node_.ioctl(VIDIOC_REQBUFS, &release);
  }
  ringRequested_ = false;
}

}  // namespace scanstation
