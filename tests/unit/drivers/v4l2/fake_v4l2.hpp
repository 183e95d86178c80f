#pragma once
// An in-memory V4L2 device behind the V4l2Io seam, modelling what the kernel keeps for one
// capture node: the format, the controls, the buffers (free, queued, dequeued), streaming,
// and the answers a driver gets wrong (EAGAIN, EINVAL on a bad index, EBUSY on S_FMT while
// buffers exist, EIO, ENODEV). Time is a FakeClock that moves only when the driver sleeps or
// a poll times out, by exactly the poll's timeout.

#include <linux/videodev2.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scanstation/drivers/v4l2/v4l2_io.hpp"

namespace scanstation::testing {

struct FakeControl {
  std::uint32_t id = 0;
  std::string name;
  std::int32_t minimum = 0;
  std::int32_t maximum = 0;
  std::int32_t step = 1;
  std::int32_t value = 0;
  int refuseWith = 0;  // the errno S_CTRL answers (0: it takes the value)
};

struct FakeFrame {
  std::vector<std::uint8_t> bytes;         // written at the start of the buffer
  std::uint32_t flags = 0;                 // V4L2_BUF_FLAG_ERROR and the like
  std::optional<std::uint32_t> bytesUsed;  // unset: bytes.size()
  Microseconds timestamp{0};
};

class FakeV4l2Device {
 public:
  enum class BufferState { Free, Queued, Dequeued };

  // What the device is.
  std::string card = "Fake Cam";
  std::string busInfo = "usb-0000:00:14.0-3";
  std::uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<std::uint32_t> formats{V4L2_PIX_FMT_GREY};
  std::vector<FakeControl> controls;
  std::uint32_t maxBuffers = 8;

  // How S_FMT answers: the asked size and format, unless told otherwise.
  std::optional<std::pair<std::uint32_t, std::uint32_t>> answeredSize;
  std::uint32_t rowPadding = 0;  // bytes after each row
  std::optional<std::uint32_t> answeredSizeImage;

  // What the camera sends: one frame per DQBUF, after the errnos queued before them.
  std::deque<FakeFrame> frames;
  std::deque<int> dqbufErrors;
  std::deque<short> pollAnswers;  // given before the modelled answer (POLLERR, say)
  bool pollAlwaysReady = false;   // as umockdev's regular-file node: "no frame" shows as EAGAIN
  bool unplugged = false;         // ENODEV to everything from now on

  // What the driver did.
  v4l2_pix_format format{};
  bool streaming = false;
  std::vector<BufferState> buffers;
  int streamOns = 0;
  int dqbufCalls = 0;
  int mappings = 0;
  int callsAfterGone = 0;  // ioctl, mmap or poll after ENODEV was answered

  std::size_t count(BufferState state) const;
  FakeControl* control(std::uint32_t id);

 private:
  friend class FakeV4l2Io;
  int ioctl(unsigned long request, void* argument);
  short poll(short events);
  bool frameReady() const;
  int dequeue(v4l2_buffer& buffer);
  int setFormat(v4l2_format& format);
  int queryControl(v4l2_queryctrl& query) const;

  std::vector<std::vector<std::uint8_t>> memory_;
  std::deque<std::uint32_t> queue_;
  std::uint32_t sequence_ = 0;
  bool gone_ = false;
};

class FakeV4l2Io final : public V4l2Io {
 public:
  FakeV4l2Device& addDevice(const std::string& node);
  void addLink(const std::string& link, const std::string& node);
  std::map<std::string, int> openErrors;  // path -> errno
  std::function<void()> onPoll;           // runs at each poll, before it answers
  FakeClock& fakeClock() { return clock_; }
  int openDescriptors() const { return static_cast<int>(open_.size()); }

  SysResult<int> open(const std::string& path) override;
  void close(int fd) override;
  SysResult<int> ioctl(int fd, unsigned long request, void* argument) override;
  SysResult<void*> mmap(int fd, std::size_t length, std::int64_t offset) override;
  void munmap(void* address, std::size_t length) override;
  SysResult<short> poll(int fd, short events, Microseconds timeout) override;
  std::vector<std::string> listDirectory(const std::string& path) override;
  SysResult<std::string> realPath(const std::string& path) override;
  Clock& clock() override { return clock_; }

 private:
  FakeV4l2Device* deviceOf(int fd);

  std::map<std::string, std::unique_ptr<FakeV4l2Device>> devices_;
  std::map<std::string, std::string> links_;
  std::map<int, FakeV4l2Device*> open_;
  std::map<void*, FakeV4l2Device*> mapped_;
  int nextFd_ = 10;
  FakeClock clock_;
};

// Frame bytes: every pixel of row y, column x is `pixel(x, y)`, in the format's layout, each
// row followed by `padding` bytes of 0xEE.
std::vector<std::uint8_t> frameBytes(std::uint32_t fourcc, int width, int height, std::uint32_t padding,
                                     const std::function<std::uint8_t(int, int)>& pixel);

}  // namespace scanstation::testing
