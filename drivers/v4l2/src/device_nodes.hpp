#pragma once
// Finding V4L2 nodes: the /dev/videoN nodes, and udev's stable links under /dev/v4l/by-id,
// whose names carry the camera's serial ("usb-<vendor>_<product>_<SERIAL>-video-index0").

#include <string>
#include <string_view>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/drivers/v4l2/v4l2_io.hpp"

namespace scanstation {

inline constexpr std::string_view kByIdDirectory = "/dev/v4l/by-id";

struct ByIdLink {
  std::string path;    // /dev/v4l/by-id/usb-..._SERIAL-video-index0
  std::string node;    // what it resolves to (/dev/video2)
  std::string serial;  // the last '_'-separated part of the name
};

// The serial a by-id link's name carries; empty where the name is not of that form. udev's
// names are vendor_product_serial with spaces as '_', so a camera without a serial whose
// product name has a '_' reads as having its last word as serial (see the docs).
std::string serialFromByIdName(std::string_view name);

// The capture links ("-video-index0") under /dev/v4l/by-id, sorted by name.
std::vector<ByIdLink> byIdLinks(V4l2Io& io);

// The path of the camera with this serial; NotFound or InvalidInput (several) naming what there is.
Result<std::string> findBySerial(V4l2Io& io, const std::string& serial);

// /dev/video0, /dev/video1, ... in order of their number.
std::vector<std::string> videoNodes(V4l2Io& io);

}  // namespace scanstation
