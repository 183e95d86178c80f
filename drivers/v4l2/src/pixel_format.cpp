#include "pixel_format.hpp"

#include <linux/videodev2.h>

#include <array>
#include <cstring>

namespace scanstation {

std::size_t PixelLayout::bytesNeeded() const {
  if (height <= 0) return 0;
  return bytesPerLine * static_cast<std::size_t>(height - 1) +
         static_cast<std::size_t>(width) * static_cast<std::size_t>(bytesPerPixel(fourcc));
}

std::span<const std::uint32_t> preferredFormats() {
  static constexpr std::array<std::uint32_t, 3> kFormats{V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y16, V4L2_PIX_FMT_YUYV};
  return kFormats;
}

int bytesPerPixel(std::uint32_t fourcc) {
  switch (fourcc) {
    case V4L2_PIX_FMT_GREY:
      return 1;
    case V4L2_PIX_FMT_Y16:
    case V4L2_PIX_FMT_YUYV:
      return 2;
    default:
      return 0;
  }
}

std::string fourccName(std::uint32_t fourcc) {
  std::string name;
  for (int shift = 0; shift < 32; shift += 8) {
    const char c = static_cast<char>((fourcc >> shift) & 0xff);
    name += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return name;
}

GrayImage toGray(const PixelLayout& layout, const std::uint8_t* data) {
  GrayImage image(layout.width, layout.height);
  // Y16 is little-endian, so its high byte is the second; YUYV's Y is every even byte.
  const int stride = bytesPerPixel(layout.fourcc);
  const int offset = layout.fourcc == V4L2_PIX_FMT_Y16 ? 1 : 0;
  for (int y = 0; y < layout.height; ++y) {
    const std::uint8_t* row = data + static_cast<std::size_t>(y) * layout.bytesPerLine + offset;
    std::uint8_t* out = &image.at(0, y);
    if (stride == 1) {
      std::memcpy(out, row, static_cast<std::size_t>(layout.width));
      continue;
    }
    for (int x = 0; x < layout.width; ++x) out[x] = row[static_cast<std::size_t>(x) * stride];
  }
  return image;
}

}  // namespace scanstation
