#pragma once
// 8-bit grayscale PNG, the format of every recorded frame.

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/common/gray_image.hpp"

namespace scanstation {

// Encoding is tuned for speed (a booth writes hundreds of frames per scan) and is
// deterministic: the same pixels always give the same bytes.
Result<std::vector<std::byte>> encodePng(const GrayImage& image);
// Rejects anything but a complete, 8-bit, single-channel PNG. `source` names it in messages.
Result<GrayImage> decodePng(std::span<const std::byte> bytes, std::string_view source);

}  // namespace scanstation
