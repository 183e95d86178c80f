#include "format_negotiation.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>

namespace scanstation {
namespace {

std::string sizeText(std::uint32_t width, std::uint32_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string formatList(const std::vector<std::uint32_t>& formats) {
  if (formats.empty()) return "none";
  std::string list;
  for (const auto fourcc : formats) list += (list.empty() ? "" : ", ") + fourccName(fourcc);
  return list;
}

// The layout S_FMT answered, or why it cannot be streamed from.
Result<PixelLayout> checkedLayout(const V4l2Node& node, const v4l2_pix_format& answer) {
  PixelLayout layout{answer.pixelformat, static_cast<int>(answer.width), static_cast<int>(answer.height),
                     answer.bytesperline, answer.sizeimage};
  const std::size_t rowBytes = static_cast<std::size_t>(layout.width) * bytesPerPixel(layout.fourcc);
  // A driver may leave bytesperline 0 for "no padding".
  if (layout.bytesPerLine == 0) layout.bytesPerLine = rowBytes;
  if (layout.bytesPerLine < rowBytes)
    return fail(ErrorCode::Device, "camera " + node.name() + ": VIDIOC_S_FMT answered bytesperline " +
                                       std::to_string(layout.bytesPerLine) + ", shorter than a row of " +
                                       sizeText(answer.width, answer.height) + " " + fourccName(layout.fourcc) + " (" +
                                       std::to_string(rowBytes) + " bytes)");
  if (layout.sizeImage < layout.bytesNeeded())
    return fail(ErrorCode::Device, "camera " + node.name() + ": VIDIOC_S_FMT answered sizeimage " +
                                       std::to_string(layout.sizeImage) + ", too small for " +
                                       sizeText(answer.width, answer.height) + " " + fourccName(layout.fourcc) + " (" +
                                       std::to_string(layout.bytesNeeded()) + " bytes)");
  return layout;
}

}  // namespace

Result<std::vector<std::uint32_t>> offeredFormats(V4l2Node& node) {
  std::vector<std::uint32_t> formats;
  for (std::uint32_t index = 0;; ++index) {
    v4l2_fmtdesc description{};
    description.index = index;
    description.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    const int error = node.ioctl(VIDIOC_ENUM_FMT, &description);
    if (error == EINVAL) return formats;  // the end of the list
    if (error != 0) return fail(node.failure("VIDIOC_ENUM_FMT #" + std::to_string(index), error));
    formats.push_back(description.pixelformat);
  }
}

Result<PixelLayout> negotiateFormat(V4l2Node& node, int width, int height) {
  const auto offered = offeredFormats(node);
  if (!offered) return fail(offered.error());
  std::vector<std::uint32_t> candidates;
  for (const auto fourcc : preferredFormats())
    if (std::ranges::find(*offered, fourcc) != offered->end()) candidates.push_back(fourcc);
  if (candidates.empty())
    return fail(ErrorCode::Unsupported,
                "camera " + node.name() + " offers " + formatList(*offered) + "; the driver needs GREY, Y16 or YUYV");

  const std::string wanted = sizeText(static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height));
  std::string answers;
  for (const auto fourcc : candidates) {
    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    format.fmt.pix.width = static_cast<std::uint32_t>(width);
    format.fmt.pix.height = static_cast<std::uint32_t>(height);
    format.fmt.pix.pixelformat = fourcc;
    format.fmt.pix.field = V4L2_FIELD_NONE;
    const int error = node.ioctl(VIDIOC_S_FMT, &format);
    if (error == EBUSY)
      return fail(ErrorCode::Device, "camera " + node.name() + ": VIDIOC_S_FMT " + wanted + " " + fourccName(fourcc) +
                                         " refused: the device is busy (another program is streaming from it)");
    if (error != 0) return fail(node.failure("VIDIOC_S_FMT " + wanted + " " + fourccName(fourcc), error));
    const v4l2_pix_format& answer = format.fmt.pix;
    if (answer.pixelformat == fourcc && static_cast<int>(answer.width) == width &&
        static_cast<int>(answer.height) == height)
      return checkedLayout(node, answer);
    answers += (answers.empty() ? "" : ", ") + std::string("for ") + fourccName(fourcc) + " it gives " +
               sizeText(answer.width, answer.height) + " " + fourccName(answer.pixelformat);
  }
  return fail(ErrorCode::Unsupported,
              "camera " + node.name() + " cannot capture " + wanted + ": asked for " + wanted + ", " + answers);
}

}  // namespace scanstation
