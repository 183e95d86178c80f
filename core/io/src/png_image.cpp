#include "scanstation/io/png_image.hpp"

#include <png.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace scanstation {
namespace {

// libpng's simplified API reports errors through the image struct, not longjmp, so no
// C++ object is ever skipped over.
struct PngImage {
  png_image image{};
  PngImage() { image.version = PNG_IMAGE_VERSION; }
  ~PngImage() { png_image_free(&image); }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;
};

constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

// Every chunk must fit in the bytes: libpng allocates a chunk's buffer from its length field
// before reading it, so 46 bytes claiming a 2 GB text chunk made it allocate 2 GB
// (fuzz/regressions/png). A chunk before the image data is the header's problem, from there on
// the data's, as libpng would report them.
Status checkChunkLengths(std::span<const std::byte> bytes, const std::string& where) {
  bool inData = false;
  for (std::size_t at = sizeof kSignature; at < bytes.size();) {
    const std::size_t left = bytes.size() - at;  // a chunk: length (4, big-endian), type (4), data, CRC (4)
    std::uint32_t length = 0;
    char type[4] = {};
    if (left >= 8) {
      for (std::size_t i = 0; i < 4; ++i) length = length << 8 | std::to_integer<std::uint32_t>(bytes[at + i]);
      std::memcpy(type, bytes.data() + at + 4, 4);
    }
    inData = inData || std::memcmp(type, "IDAT", 4) == 0;
    if (left < 12 || length > left - 12)
      return fail(ErrorCode::Corrupt, where +
                                          (inData ? ": truncated or corrupt PNG data: " : ": unreadable PNG header: ") +
                                          "the chunk at byte " + std::to_string(at) +
                                          (left < 12 ? " is cut short"
                                                     : " claims " + std::to_string(length) + " bytes, of which " +
                                                           std::to_string(left - 12) + " are there"));
    if (std::memcmp(type, "IEND", 4) == 0) break;
    at += 12 + length;
  }
  return {};
}

}  // namespace

Result<std::vector<std::byte>> encodePng(const GrayImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height)
    return fail(ErrorCode::InvalidInput, "cannot encode an image of " + std::to_string(image.width) + "x" +
                                             std::to_string(image.height) + " with " +
                                             std::to_string(image.pixels.size()) + " pixels");
  PngImage png;
  png.image.width = static_cast<png_uint_32>(image.width);
  png.image.height = static_cast<png_uint_32>(image.height);
  png.image.format = PNG_FORMAT_GRAY;
  png.image.flags = PNG_IMAGE_FLAG_FAST;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png.image, nullptr, &size, 0, image.pixels.data(), 0, nullptr))
    return fail(ErrorCode::Io, std::string("PNG encoding failed: ") + png.image.message);
  std::vector<std::byte> out(size);
  if (!png_image_write_to_memory(&png.image, out.data(), &size, 0, image.pixels.data(), 0, nullptr))
    return fail(ErrorCode::Io, std::string("PNG encoding failed: ") + png.image.message);
  out.resize(size);
  return out;
}

Result<GrayImage> decodePng(std::span<const std::byte> bytes, std::string_view source) {
  const std::string where(source);
  if (bytes.size() < sizeof kSignature || std::memcmp(bytes.data(), kSignature, sizeof kSignature) != 0)
    return fail(ErrorCode::Corrupt, where + ": not a PNG file (bad signature)");
  if (Status chunks = checkChunkLengths(bytes, where); !chunks) return fail(chunks.error());
  PngImage png;
  if (!png_image_begin_read_from_memory(&png.image, bytes.data(), bytes.size()))
    return fail(ErrorCode::Corrupt, where + ": unreadable PNG header: " + png.image.message);
  // A crafted header must not make us allocate gigabytes: no camera of ours is this large.
  constexpr png_uint_32 kMaxSide = 16384;
  if (png.image.width > kMaxSide || png.image.height > kMaxSide)
    return fail(ErrorCode::InvalidInput, where + ": PNG of " + std::to_string(png.image.width) + "x" +
                                             std::to_string(png.image.height) + " is larger than any camera (" +
                                             std::to_string(kMaxSide) + " per side)");
  // Frames are 8-bit gray; refuse to silently convert colour or 16-bit images.
  if (png.image.format != PNG_FORMAT_GRAY) return fail(ErrorCode::InvalidInput, where + ": PNG is not 8-bit grayscale");
  GrayImage image(static_cast<int>(png.image.width), static_cast<int>(png.image.height));
  if (!png_image_finish_read(&png.image, nullptr, image.pixels.data(), 0, nullptr))
    return fail(ErrorCode::Corrupt, where + ": truncated or corrupt PNG data: " + png.image.message);
  return image;
}

}  // namespace scanstation
