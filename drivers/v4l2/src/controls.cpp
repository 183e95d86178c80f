#include "controls.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

namespace scanstation {
namespace {

using ControlInfo = std::optional<v4l2_queryctrl>;

std::string controlName(const v4l2_queryctrl& control) {
  return std::string(reinterpret_cast<const char*>(control.name),
                     strnlen(reinterpret_cast<const char*>(control.name), sizeof(control.name)));
}

bool sameNameIgnoringCase(std::string_view a, std::string_view b) {
  return std::ranges::equal(a, b, [](char x, char y) {
    return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
  });
}

// The control's description, or nothing where the camera has no such control (or has it
// disabled).
Result<ControlInfo> queryControl(V4l2Node& node, std::uint32_t id) {
  v4l2_queryctrl control{};
  control.id = id;
  const int error = node.ioctl(VIDIOC_QUERYCTRL, &control);
  if (error == EINVAL) return ControlInfo{};
  if (error != 0) {
    char hex[16];
    std::snprintf(hex, sizeof(hex), "0x%08x", id);
    return fail(node.failure(std::string("VIDIOC_QUERYCTRL ") + hex, error));
  }
  if (control.flags & V4L2_CTRL_FLAG_DISABLED) return ControlInfo{};
  return ControlInfo{control};
}

// Walks the camera's controls (QUERYCTRL with V4L2_CTRL_FLAG_NEXT_CTRL) for one by its name.
Result<ControlInfo> findControlNamed(V4l2Node& node, std::string_view name) {
  std::uint32_t last = 0;
  for (;;) {
    v4l2_queryctrl control{};
    control.id = last | V4L2_CTRL_FLAG_NEXT_CTRL;
    const int error = node.ioctl(VIDIOC_QUERYCTRL, &control);
    if (error == EINVAL) return ControlInfo{};  // past the last control
    if (error != 0) return fail(node.failure("VIDIOC_QUERYCTRL (listing the controls)", error));
    // A driver that does not move on would have this loop forever.
    if (control.id <= last) return ControlInfo{};
    last = control.id;
    if (!(control.flags & V4L2_CTRL_FLAG_DISABLED) && sameNameIgnoringCase(controlName(control), name))
      return ControlInfo{control};
  }
}

// Sets the control to `value` clamped to its range and snapped to its step.
Status setControl(V4l2Node& node, const v4l2_queryctrl& control, long value, const std::string& asked) {
  const long step = std::max<long>(control.step, 1);
  long clamped = std::clamp<long>(value, control.minimum, control.maximum);
  clamped = control.minimum + (clamped - control.minimum) / step * step;
  v4l2_control setting{control.id, static_cast<std::int32_t>(clamped)};
  const int error = node.ioctl(VIDIOC_S_CTRL, &setting);
  if (error == 0) return {};
  return fail(node.failure("VIDIOC_S_CTRL " + controlName(control) + " = " + std::to_string(clamped) + " (asked " +
                               asked + ", range " + std::to_string(control.minimum) + ".." +
                               std::to_string(control.maximum) + ")",
                           error, ErrorCode::Device));
}

Status setExposure(V4l2Node& node, int exposureUs) {
  const auto automatic = queryControl(node, V4L2_CID_EXPOSURE_AUTO);
  if (!automatic) return fail(automatic.error());
  if (*automatic) {
    if (auto set = setControl(node, **automatic, V4L2_EXPOSURE_MANUAL, "manual exposure"); !set) return set;
  }
  const auto absolute = queryControl(node, V4L2_CID_EXPOSURE_ABSOLUTE);
  if (!absolute) return fail(absolute.error());
  if (!*absolute)
    return fail(ErrorCode::Unsupported,
                "camera " + node.name() + " has no exposure control (V4L2_CID_EXPOSURE_ABSOLUTE), so its exposure of " +
                    std::to_string(exposureUs) + " us cannot be set");
  const long units = std::max(1L, std::lround(exposureUs / 100.0));  // the control counts 100 us
  return setControl(node, **absolute, units,
                    std::to_string(exposureUs) + " us = " + std::to_string(units) + " x 100 us");
}

Status setGain(V4l2Node& node, int gain) {
  const auto control = queryControl(node, V4L2_CID_GAIN);
  if (!control) return fail(control.error());
  if (!*control)
    return fail(ErrorCode::Unsupported, "camera " + node.name() + " has no gain control (V4L2_CID_GAIN), so gain " +
                                            std::to_string(gain) + " cannot be set");
  return setControl(node, **control, gain, std::to_string(gain));
}

Status setTriggerMode(V4l2Node& node, bool external) {
  const auto control = findControlNamed(node, kTriggerModeControl);
  if (!control) return fail(control.error());
  if (!*control) {
    if (!external) return {};  // a camera without the control is free-running already
    return fail(ErrorCode::Unsupported,
                "camera " + node.name() + " has no \"" + std::string(kTriggerModeControl) +
                    "\" control, so it cannot wait for the external trigger (install the vendor's UVC extension "
                    "mapping, or set the head to free-running)");
  }
  return setControl(node, **control, external ? 1 : 0, external ? "external trigger" : "free-running");
}

}  // namespace

Status applyControls(V4l2Node& node, const CameraSettings& settings) {
  if (auto set = setExposure(node, settings.exposureUs); !set) return set;
  if (settings.gain) {
    if (auto set = setGain(node, *settings.gain); !set) return set;
  }
  return setTriggerMode(node, settings.externalTrigger);
}

}  // namespace scanstation
