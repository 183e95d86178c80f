// Opening a camera by path or serial, and listing the cameras present.

#include <linux/videodev2.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "device_nodes.hpp"
#include "format_negotiation.hpp"
#include "scanstation/drivers/v4l2/v4l2_camera.hpp"
#include "v4l2_camera_device.hpp"

namespace scanstation {
namespace {

constexpr std::uint32_t kNeededCapabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;

Result<int> openNode(V4l2Io& io, const std::string& path) {
  const auto fd = io.open(path);
  if (fd) return *fd;
  const std::string name = "camera " + path;
  switch (fd.error()) {
    case ENOENT:
      return fail(ErrorCode::NotFound, name +
                                           ": no such device node (is the camera plugged in? "
                                           "`scanstation devices` lists the cameras present)");
    case EACCES:
    case EPERM:
      return fail(ErrorCode::Io, name +
                                     ": permission denied: the station's user must be in the 'video' group "
                                     "(docs/drivers/v4l2-camera.md)");
    case ENODEV:
    case ENXIO:
      return fail(ErrorCode::Disconnected,
                  name + ": the node is there but its device is gone (" + std::strerror(fd.error()) + ")");
    default:
      return fail(ErrorCode::Io, name + ": open failed: " + std::strerror(fd.error()));
  }
}

struct Capability {
  std::string card;
  std::string busInfo;
  std::uint32_t capabilities = 0;  // the node's own (device_caps) where the driver reports them

  bool canStreamCapture() const { return (capabilities & kNeededCapabilities) == kNeededCapabilities; }
};

std::string fixedString(const std::uint8_t* text, std::size_t size) {
  const char* chars = reinterpret_cast<const char*>(text);
  return std::string(chars, strnlen(chars, size));
}

Result<Capability> queryCapability(V4l2Node& node) {
  v4l2_capability answer{};
  if (const int error = node.ioctl(VIDIOC_QUERYCAP, &answer)) {
    if (error == ENOTTY)
      return fail(ErrorCode::Unsupported,
                  "camera " + node.name() + " is not a V4L2 device (VIDIOC_QUERYCAP: " + std::strerror(error) + ")");
    return fail(node.failure("VIDIOC_QUERYCAP", error));
  }
  const std::uint32_t capabilities =
      (answer.capabilities & V4L2_CAP_DEVICE_CAPS) ? answer.device_caps : answer.capabilities;
  return Capability{fixedString(answer.card, sizeof(answer.card)),
                    fixedString(answer.bus_info, sizeof(answer.bus_info)), capabilities};
}

// The by-id link that is this path or resolves to the same node.
const ByIdLink* linkOf(V4l2Io& io, const std::vector<ByIdLink>& links, const std::string& path) {
  const auto node = io.realPath(path);
  for (const auto& link : links)
    if (link.path == path || (node && link.node == *node)) return &link;
  return nullptr;
}

}  // namespace

Result<std::unique_ptr<Camera>> openV4l2Camera(const std::string& pathOrSerial, std::shared_ptr<V4l2Io> io) {
  std::string path = pathOrSerial;
  if (path.find('/') == std::string::npos) {
    auto found = findBySerial(*io, pathOrSerial);
    if (!found) return fail(found.error());
    path = *found;
  }
  // The node a stable link points at now is the one opened (umockdev, too, knows a device only
  // by its node's own path); the identity keeps the path it was asked by.
  const auto resolved = io->realPath(path);
  const auto fd = openNode(*io, resolved ? *resolved : path);
  if (!fd) return fail(fd.error());
  V4l2Node node(*io, *fd, path);
  const auto capability = queryCapability(node);
  if (!capability || !capability->canStreamCapture()) {
    io->close(*fd);
    if (!capability) return fail(capability.error());
    char hex[16];
    std::snprintf(hex, sizeof(hex), "0x%08x", capability->capabilities);
    return fail(ErrorCode::Unsupported, "camera " + cameraName(path, capability->card) +
                                            " cannot capture video through streaming buffers " + "(its capabilities " +
                                            hex +
                                            " lack VIDEO_CAPTURE or STREAMING; a UVC camera's video-index1 "
                                            "node is its metadata, not its picture)");
  }
  const auto links = byIdLinks(*io);
  const ByIdLink* link = linkOf(*io, links, path);
  CameraIdentity identity{path, capability->card, capability->busInfo, link ? link->serial : std::string()};
  return std::make_unique<V4l2CameraDevice>(std::move(io), *fd, std::move(identity));
}

Result<std::vector<V4l2CameraInfo>> listV4l2Cameras(std::shared_ptr<V4l2Io> io) {
  const auto links = byIdLinks(*io);
  std::vector<V4l2CameraInfo> cameras;
  for (const auto& path : videoNodes(*io)) {
    V4l2CameraInfo info;
    info.node = path;
    const ByIdLink* link = linkOf(*io, links, path);
    info.identity.path = link ? link->path : path;
    if (link) info.identity.serial = link->serial;
    const auto fd = openNode(*io, path);
    if (!fd) {
      info.problem = fd.error().message;
      cameras.push_back(std::move(info));
      continue;
    }
    V4l2Node node(*io, *fd, path);
    const auto capability = queryCapability(node);
    if (capability && !capability->canStreamCapture()) {
      io->close(*fd);
      continue;  // not a camera's picture node
    }
    if (capability) {
      info.identity.card = capability->card;
      info.identity.busInfo = capability->busInfo;
      const auto formats = offeredFormats(node);
      if (formats)
        for (const auto fourcc : *formats) info.formats.push_back(fourccName(fourcc));
      else
        info.problem = formats.error().message;
    } else {
      info.problem = capability.error().message;
    }
    io->close(*fd);
    cameras.push_back(std::move(info));
  }
  return cameras;
}

}  // namespace scanstation
