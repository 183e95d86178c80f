# A rig wrapper that tees what a live rig captures into recordings for the simulated rig.
scanstation_module(NAME recording_rig
  SOURCES src/recording_rig.cpp src/recording_frames.cpp
  PUBLIC_DEPS scanstation::drivers scanstation::io
  PRIVATE_DEPS spdlog::spdlog)
