#pragma once
// The 8-bit grey pixel formats the driver can take from a camera, and their conversion to a
// GrayImage.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "scanstation/common/gray_image.hpp"

namespace scanstation {

// What S_FMT settled on.
struct PixelLayout {
  std::uint32_t fourcc = 0;
  int width = 0;
  int height = 0;
  std::size_t bytesPerLine = 0;  // a row and its padding
  std::size_t sizeImage = 0;     // a whole frame as the driver sizes it

  // The fewest bytes that hold every pixel (the last row needs no padding).
  std::size_t bytesNeeded() const;
};

// GREY, Y16, YUYV: the formats the driver takes, in the order it prefers them.
std::span<const std::uint32_t> preferredFormats();
// 1 for GREY, 2 for Y16 and YUYV, 0 for any other.
int bytesPerPixel(std::uint32_t fourcc);
std::string fourccName(std::uint32_t fourcc);

// `data` holds at least layout.bytesNeeded() bytes. Y16 keeps its high byte, YUYV its Y.
GrayImage toGray(const PixelLayout& layout, const std::uint8_t* data);

}  // namespace scanstation
