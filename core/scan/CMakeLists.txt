scanstation_module(NAME scan
  SOURCES src/decode.cpp src/triangulate.cpp
  PUBLIC_DEPS scanstation::rig)
