#pragma once
// The V4L2 camera: format, controls and an mmap streaming ring on one open node.
//
// Threads: one thread calls start, waitFrame and stop; interrupt() may come from any thread.

#include <atomic>
#include <cstddef>
#include <memory>
#include <string_view>
#include <vector>

#include "pixel_format.hpp"
#include "scanstation/drivers/camera.hpp"
#include "scanstation/drivers/v4l2/v4l2_io.hpp"
#include "v4l2_node.hpp"

struct v4l2_buffer;

namespace scanstation {

class V4l2CameraDevice final : public Camera {
 public:
  // Takes over `fd`, already checked to be a streaming capture device.
  V4l2CameraDevice(std::shared_ptr<V4l2Io> io, int fd, CameraIdentity identity);
  ~V4l2CameraDevice() override;
  V4l2CameraDevice(const V4l2CameraDevice&) = delete;
  V4l2CameraDevice& operator=(const V4l2CameraDevice&) = delete;

  const CameraIdentity& identity() const override { return identity_; }
  Status start(const CameraSettings& settings) override;
  Result<CameraFrame> waitFrame(Microseconds timeout) override;
  void interrupt() override { interrupted_ = true; }
  void stop() override;

 private:
  struct MappedBuffer {
    void* address = nullptr;
    std::size_t length = 0;
  };

  Status mapRing(std::size_t count);
  Status queueBuffer(std::uint32_t index);
  Status startStreaming();
  // EIO from the device: restart the stream once; a second in a row is the end.
  Status restartAfterError(std::string_view what);
  // Copies the dequeued buffer out, gives it back to the driver, and judges it.
  Result<CameraFrame> takeFrame(const v4l2_buffer& buffer);

  std::shared_ptr<V4l2Io> io_;
  V4l2Node node_;
  CameraIdentity identity_;
  PixelLayout layout_;
  std::vector<MappedBuffer> ring_;
  bool ringRequested_ = false;  // REQBUFS gave buffers that REQBUFS 0 must free
  bool streaming_ = false;
  int errorsInARow_ = 0;
  std::atomic<bool> interrupted_{false};
};

}  // namespace scanstation
