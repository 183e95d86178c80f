#pragma once
// Choosing and setting the capture format: the requested size in the most preferred grey
// format the camera offers, and S_FMT's answer checked before anything is streamed.

#include <cstdint>
#include <vector>

#include "pixel_format.hpp"
#include "v4l2_node.hpp"

namespace scanstation {

// The FourCCs that VIDIOC_ENUM_FMT lists for video capture.
Result<std::vector<std::uint32_t>> offeredFormats(V4l2Node& node);

Result<PixelLayout> negotiateFormat(V4l2Node& node, int width, int height);

}  // namespace scanstation
