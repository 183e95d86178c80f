# The pipeline's stages as the tools drive them (the scanstation command and scanstationd):
# the rig chosen from its address, a capture into a recording, a recording into memory.
scanstation_module(NAME pipeline
  SOURCES src/rig_address.cpp src/capture.cpp src/processed_scan.cpp
  PUBLIC_DEPS scanstation::drivers scanstation::io scanstation::fusion
  PRIVATE_DEPS scanstation::recording_rig scanstation::replay scanstation::hardware)
