#pragma once
// The one seam under the V4L2 camera driver: every system call it makes (open, close, ioctl,
// mmap, munmap, poll, and the directory look-ups that find cameras) goes through a V4l2Io, so
// a unit test can answer each one from an in-memory model of the device and its time.
//
// Each call returns what the system call returns, or the errno it failed with.

#include <cstddef>
#include <cstdint>
#include <expected>
#include <memory>
#include <string>
#include <vector>

#include "scanstation/common/clock.hpp"

namespace scanstation {

template <typename T>
using SysResult = std::expected<T, int>;  // the value, or the errno

class V4l2Io {
 public:
  virtual ~V4l2Io() = default;

  // Opens a device node read-write, non-blocking, close-on-exec: the file descriptor.
  virtual SysResult<int> open(const std::string& path) = 0;
  virtual void close(int fd) = 0;
  // ioctl(2) with EINTR retried; the ioctl's (non-negative) return value.
  virtual SysResult<int> ioctl(int fd, unsigned long request, void* argument) = 0;
  // A shared, read-write mapping of `length` bytes of the device at `offset`.
  virtual SysResult<void*> mmap(int fd, std::size_t length, std::int64_t offset) = 0;
  virtual void munmap(void* address, std::size_t length) = 0;
  // poll(2) on one descriptor: the events that came (0 when the timeout passed first).
  virtual SysResult<short> poll(int fd, short events, Microseconds timeout) = 0;

  // The names in a directory (without "." and ".."); empty when it does not exist.
  virtual std::vector<std::string> listDirectory(const std::string& path) = 0;
  // The path with every symbolic link resolved (realpath(3)).
  virtual SysResult<std::string> realPath(const std::string& path) = 0;

  // The time the driver's deadlines are measured on, and its short waits are slept on.
  virtual Clock& clock() = 0;
};

// The real system calls, on the steady clock.
std::shared_ptr<V4l2Io> systemV4l2Io();

}  // namespace scanstation
