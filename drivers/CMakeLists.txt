scanstation_module(NAME drivers
  SOURCES src/rig.cpp src/rig_event.cpp
  PUBLIC_DEPS scanstation::rig
  PRIVATE_DEPS spdlog::spdlog)
