# The hardware interface (the Rig state machine and the device interfaces the hardware rig is
# composed of), then one folder per real backend, then the hardware rig that composes them.
scanstation_module(NAME drivers
  SOURCES src/rig.cpp src/rig_event.cpp src/head_controller.cpp
  PUBLIC_DEPS scanstation::rig
  PRIVATE_DEPS spdlog::spdlog)

find_package(PkgConfig REQUIRED)
add_subdirectory(v4l2)
add_subdirectory(usb)
add_subdirectory(gpio)
add_subdirectory(hardware)
add_subdirectory(recording)
