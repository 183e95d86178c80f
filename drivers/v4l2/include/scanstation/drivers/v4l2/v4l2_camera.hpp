#pragma once
// The camera of a head on Video4Linux2 (a UVC camera, or any capture device that streams
// through mmap buffers). docs/drivers/v4l2-camera.md says what it needs of a camera.

#include <memory>
#include <string>
#include <vector>

#include "scanstation/drivers/camera.hpp"
#include "scanstation/drivers/v4l2/v4l2_io.hpp"

namespace scanstation {

// Opens one camera. `pathOrSerial` is either a path (it contains a '/': "/dev/videoN" or a
// stable link under /dev/v4l/by-id or /dev/v4l/by-path), or a serial number, found as the
// /dev/v4l/by-id link "usb-<vendor>_<product>_<SERIAL>-video-index0". Refuses a node that
// cannot capture video through streaming buffers.
Result<std::unique_ptr<Camera>> openV4l2Camera(const std::string& pathOrSerial,
                                               std::shared_ptr<V4l2Io> io = systemV4l2Io());

struct V4l2CameraInfo {
  CameraIdentity identity;           // path: the by-id link where there is one, else the node
  std::string node;                  // the /dev/videoN it is
  std::vector<std::string> formats;  // the pixel formats it offers, as FourCCs ("GREY", "YUYV")
  std::string problem;               // why it could not be asked (empty when it could)
};

// The video capture devices present (/dev/video*). Nodes that are not capture devices (a UVC
// camera's metadata node) are left out; nodes that cannot be opened are listed with the reason.
Result<std::vector<V4l2CameraInfo>> listV4l2Cameras(std::shared_ptr<V4l2Io> io = systemV4l2Io());

}  // namespace scanstation
