# The hardware rig: composes each head's camera and projector controller and the GPIO board's
# lines per the station's wiring, and runs the capture schedule with them.
scanstation_module(NAME hardware
  SOURCES src/station_wiring.cpp src/hardware_rig.cpp
  PUBLIC_DEPS scanstation::drivers
  PRIVATE_DEPS tomlplusplus::tomlplusplus spdlog::spdlog)
