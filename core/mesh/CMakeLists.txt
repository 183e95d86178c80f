scanstation_module(NAME mesh
  SOURCES src/triangle_mesh.cpp src/mesh_distance.cpp src/mesh_topology.cpp src/self_intersection.cpp
    src/mesh_edges.cpp src/mesh_smoothing.cpp src/loop_subdivision.cpp
  PUBLIC_DEPS scanstation::common
  PRIVATE_DEPS embree)
