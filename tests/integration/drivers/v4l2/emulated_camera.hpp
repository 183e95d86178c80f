#pragma once
// An emulated V4L2 capture device for tests through the real system calls: a UMockdevIoctlBase
// handler that answers a UVC-like camera's ioctls on a node of a given umockdev testbed.
//
// What it models: QUERYCAP (VIDEO_CAPTURE | STREAMING), ENUM_FMT / G_FMT / S_FMT over the
// formats it is given (GREY, Y16, YUYV; any size unless sizes are given), QUERYCTRL (exact
// and V4L2_CTRL_FLAG_NEXT_CTRL) / G_CTRL / S_CTRL for exposure (auto and absolute, 100 us
// units), gain and a private "Trigger Mode", and mmap streaming (REQBUFS, QUERYBUF, QBUF,
// DQBUF, STREAMON, STREAMOFF). The node is a regular file (umockdev's `N: videoK=00`), so a
// client's mmap of it maps that file: REQBUFS sizes the backing file (each buffer page-aligned)
// and DQBUF writes the frame into it at the buffer's offset. poll() on it is always ready, so
// "no frame yet" is DQBUF's EAGAIN, as with a non-blocking real device.
//
// Frames come from a queue (queueFrames) before the source (setFrameSource); with neither, or
// while stopDelivering is on, DQBUF answers EAGAIN. Each is stamped with CLOCK_MONOTONIC and
// a sequence counting from 0 at each STREAMON. A frame of another size than the negotiated
// one is delivered flagged V4L2_BUF_FLAG_ERROR.
//
// Threads: umockdev answers the ioctls on its own thread; every call here may come from any
// thread. Several cameras may be attached to one testbed (each its own node and serial).

#include <umockdev.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scanstation/common/clock.hpp"
#include "scanstation/common/error.hpp"
#include "scanstation/common/gray_image.hpp"

namespace scanstation::testing {

struct EmulatedCameraSpec {
  int index = 0;  // the node is /dev/video<index>; the USB port 1-<index + 1>
  std::string card = "Emulated HeadCam";
  std::string vendor = "Acme";
  std::string product = "HeadCam";
  std::string serial = "EMU0000";            // empty: no /dev/v4l/by-id link, as a camera without a serial
  std::vector<std::string> formats{"GREY"};  // FourCCs offered, in ENUM_FMT order
  std::vector<std::pair<int, int>> sizes;    // empty: any size; else S_FMT answers the first
  bool triggerControl = true;                // has a "Trigger Mode" control
  Microseconds frameInterval{0};             // the fastest it delivers (0: as fast as asked)
};

class EmulatedCamera {
 public:
  using FrameSource = std::function<GrayImage(std::uint32_t sequence)>;
  static constexpr std::uint32_t kTriggerModeId = 0x08000000;  // V4L2_CID_PRIVATE_BASE

  // Adds the device (sysfs, /dev/videoK, the by-id and by-path links) and answers its ioctls
  // until destroyed. The testbed must outlive it.
  static Result<std::unique_ptr<EmulatedCamera>> attach(UMockdevTestbed* testbed, EmulatedCameraSpec spec);
  ~EmulatedCamera();
  EmulatedCamera(const EmulatedCamera&) = delete;
  EmulatedCamera& operator=(const EmulatedCamera&) = delete;

  std::string nodePath() const;  // /dev/videoK
  std::string byIdPath() const;  // /dev/v4l/by-id/usb-<vendor>_<product>_<serial>-video-index0
  const EmulatedCameraSpec& spec() const { return spec_; }

  void setFrameSource(FrameSource source);
  // Wires the camera's trigger input: `edges` counts the trigger edges so far. In external
  // trigger mode (Trigger Mode at 1) the camera then exposes once per edge after STREAMON, and
  // DQBUF answers EAGAIN until an edge has come for the next frame.
  using TriggerEdges = std::function<std::uint32_t()>;
  void connectTrigger(TriggerEdges edges);
  void queueFrames(std::vector<GrayImage> frames);

  // Fault switches.
  void stopDelivering(bool stopped);        // DQBUF answers EAGAIN: the client times out
  void failDequeuesWithEio(int count = 1);  // the next `count` DQBUFs answer EIO
  void unplug();                            // every ioctl answers ENODEV from now on

  // What the client did.
  std::uint32_t framesDelivered() const;
  bool streaming() const;
  std::string negotiatedFormat() const;  // "GREY 640x480", empty before S_FMT
  std::optional<std::int32_t> control(std::uint32_t id) const;

 private:
  struct Control;
  struct Buffer;
  EmulatedCamera(UMockdevTestbed* testbed, EmulatedCameraSpec spec);
  static int onIoctl(UMockdevIoctlBase* handler, UMockdevIoctlClient* client, void* self);
  int answer(unsigned long request, void* argument);  // 0 or the errno
  int dequeue(void* argument);
  int requestBuffers(void* argument);
  std::optional<GrayImage> nextFrame();
  bool triggered() const;  // whether the next frame's trigger edge has come (under mutex_)

  UMockdevTestbed* testbed_;
  EmulatedCameraSpec spec_;
  UMockdevIoctlBase* handler_ = nullptr;
  std::string backingFile_;
  int backingFd_ = -1;

  mutable std::mutex mutex_;
  FrameSource source_;
  TriggerEdges triggerEdges_;
  std::uint32_t edgesAtStreamOn_ = 0;
  std::deque<GrayImage> queued_;
  bool stopped_ = false;
  int eioLeft_ = 0;
  bool unplugged_ = false;
  std::uint32_t fourcc_ = 0;
  int width_ = 0;
  int height_ = 0;
  std::vector<Control> controls_;
  std::vector<Buffer> buffers_;
  std::deque<std::uint32_t> queue_;
  bool streaming_ = false;
  std::uint32_t sequence_ = 0;
  std::uint32_t delivered_ = 0;
  Microseconds nextDue_{0};
};

}  // namespace scanstation::testing
