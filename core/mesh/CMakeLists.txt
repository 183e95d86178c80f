scanstation_module(NAME mesh
  SOURCES src/triangle_mesh.cpp
  PUBLIC_DEPS scanstation::common)
