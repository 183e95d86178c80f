#pragma once
// Setting a camera's exposure, gain and trigger mode through its V4L2 controls.
//
// Exposure goes to V4L2_CID_EXPOSURE_ABSOLUTE (in 100 us units) after V4L2_CID_EXPOSURE_AUTO
// is set to manual; gain to V4L2_CID_GAIN. Values are clamped to the range QUERYCTRL gives.
// UVC has no standard trigger control: external trigger is a control the camera names
// "Trigger Mode" (matched without case; a UVC extension unit mapped by the vendor's uvcdynctrl
// file, or a driver's private control), set to 1 for external trigger and 0 for free-running.

#include <string_view>

#include "scanstation/drivers/camera.hpp"
#include "v4l2_node.hpp"

namespace scanstation {

inline constexpr std::string_view kTriggerModeControl = "Trigger Mode";

Status applyControls(V4l2Node& node, const CameraSettings& settings);

}  // namespace scanstation
