scanstation_module(NAME replay
  SOURCES src/simulated_rig.cpp src/simulated_rig_address.cpp
  PUBLIC_DEPS scanstation::drivers scanstation::io)
