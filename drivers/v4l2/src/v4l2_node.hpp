#pragma once
// One open V4L2 device node: the one choke point of every call the driver makes on its file
// descriptor, and the driver's one way of naming a failed request in an error.
//
// Once a call fails with ENODEV (the camera was unplugged), the node makes no further calls on
// the descriptor: each answers ENODEV at once. Only closing it is left, to its owner.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "scanstation/common/error.hpp"
#include "scanstation/drivers/v4l2/v4l2_io.hpp"

namespace scanstation {

class V4l2Node {
 public:
  V4l2Node(V4l2Io& io, int fd, std::string name) : io_(io), fd_(fd), name_(std::move(name)) {}

  // 0 when the request succeeded, else its errno.
  int ioctl(unsigned long request, void* argument);
  SysResult<void*> mmap(std::size_t length, std::int64_t offset);
  SysResult<short> poll(short events, Microseconds timeout);

  // "camera NAME: REQUEST failed: STRERROR"; Disconnected (whatever `code`) for ENODEV.
  Error failure(std::string_view request, int error, ErrorCode code = ErrorCode::Io) const;

  bool lost() const { return lost_; }
  V4l2Io& io() { return io_; }
  int fd() const { return fd_; }
  const std::string& name() const { return name_; }

 private:
  template <typename T>
  SysResult<T> noted(SysResult<T> result);

  V4l2Io& io_;
  int fd_;
  std::string name_;
  bool lost_ = false;
};

// How the driver names a camera in its messages: "PATH (CARD)".
std::string cameraName(const std::string& path, const std::string& card);

}  // namespace scanstation
