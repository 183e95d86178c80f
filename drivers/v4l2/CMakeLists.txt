# The V4L2 camera backend (docs/drivers/v4l2-camera.md). Only the kernel's uapi headers are
# needed (linux/videodev2.h); every system call goes through the V4l2Io seam.
scanstation_module(NAME v4l2
  SOURCES
    src/system_v4l2_io.cpp
    src/v4l2_node.cpp
    src/pixel_format.cpp
    src/format_negotiation.cpp
    src/controls.cpp
    src/device_nodes.cpp
    src/v4l2_camera_device.cpp
    src/v4l2_open.cpp
  PUBLIC_DEPS scanstation::drivers)
