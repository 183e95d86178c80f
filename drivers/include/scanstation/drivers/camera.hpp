#pragma once
// What the hardware rig needs of one head's camera. The V4L2 backend (drivers/v4l2) implements
// it; the hardware rig's tests use an in-memory one.
//
// Threads: one thread drives a camera; interrupt() may come from any thread.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "scanstation/common/clock.hpp"
#include "scanstation/common/error.hpp"
#include "scanstation/common/gray_image.hpp"

namespace scanstation {

struct CameraIdentity {
  std::string path;     // the node it was opened by ("/dev/v4l/by-id/...", "/dev/video3")
  std::string card;     // the driver's name for the device
  std::string busInfo;  // where it is plugged in ("usb-0000:00:14.0-3")
  std::string serial;   // empty where the device does not report one
};

struct CameraSettings {
  int width = 0;
  int height = 0;
  int exposureUs = 0;
  std::optional<int> gain;       // the device's own units; unset leaves the device's gain
  bool externalTrigger = true;   // one exposure per trigger edge (false: free-running)
  std::size_t buffers = 4;       // the streaming ring
};

struct CameraFrame {
  GrayImage image;                // 8-bit grey whatever the device delivers (Y16 and YUYV converted)
  Microseconds timestamp{0};      // the driver's timestamp (CLOCK_MONOTONIC)
  std::uint32_t sequence = 0;     // the driver's frame counter
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual const CameraIdentity& identity() const = 0;
  // Negotiates the format, sets exposure, gain and trigger mode, maps the ring and starts
  // streaming. A camera already streaming is stopped first.
  virtual Status start(const CameraSettings& settings) = 0;
  // The next frame, waiting up to `timeout`. Fails with Timeout when none came,
  // Disconnected when the device went away, Aborted after interrupt(), Io when the device
  // failed and could not be recovered.
  virtual Result<CameraFrame> waitFrame(Microseconds timeout) = 0;
  // Makes a waitFrame in progress (or the next one) return Aborted.
  virtual void interrupt() = 0;
  // Stops streaming and unmaps the ring; harmless when not streaming.
  virtual void stop() = 0;
};

}  // namespace scanstation
