scanstation_module(NAME synth
  SOURCES src/synth_scene.cpp src/scan_synthesiser.cpp
  PUBLIC_DEPS scanstation::io scanstation::mesh
  PRIVATE_DEPS embree)
