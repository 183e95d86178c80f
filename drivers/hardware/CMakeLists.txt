# The hardware rig: composes each head's camera and projector controller and the GPIO board's
# lines per the station's wiring, and runs the capture schedule with them; the real devices it
# opens, and what `scanstation devices` lists.
scanstation_module(NAME hardware
  SOURCES src/station_wiring.cpp src/hardware_rig.cpp src/system_devices.cpp
  PUBLIC_DEPS scanstation::drivers scanstation::gpio
  PRIVATE_DEPS scanstation::v4l2 scanstation::usb tomlplusplus::tomlplusplus spdlog::spdlog)
