#include "v4l2_node.hpp"

#include <cerrno>
#include <cstring>

namespace scanstation {

template <typename T>
SysResult<T> V4l2Node::noted(SysResult<T> result) {
  if (!result && result.error() == ENODEV) lost_ = true;
  return result;
}

int V4l2Node::ioctl(unsigned long request, void* argument) {
  if (lost_) return ENODEV;
  const auto result = noted(io_.ioctl(fd_, request, argument));
  return result ? 0 : result.error();
}

SysResult<void*> V4l2Node::mmap(std::size_t length, std::int64_t offset) {
  if (lost_) return std::unexpected(ENODEV);
  return noted(io_.mmap(fd_, length, offset));
}

SysResult<short> V4l2Node::poll(short events, Microseconds timeout) {
  if (lost_) return std::unexpected(ENODEV);
  return noted(io_.poll(fd_, events, timeout));
}

Error V4l2Node::failure(std::string_view request, int error, ErrorCode code) const {
  std::string message = "camera " + name_ + ": " + std::string(request) + " failed: " + std::strerror(error);
  if (error != ENODEV) return Error{code, std::move(message)};
  return Error{ErrorCode::Disconnected, message + " (the camera was unplugged or lost its USB connection)"};
}

std::string cameraName(const std::string& path, const std::string& card) {
  return card.empty() ? path : path + " (" + card + ")";
}

}  // namespace scanstation
