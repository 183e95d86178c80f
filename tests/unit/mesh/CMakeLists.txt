scanstation_test(NAME mesh_test
  SOURCES mesh_distance_test.cpp mesh_topology_test.cpp self_intersection_test.cpp mesh_smoothing_test.cpp
    loop_subdivision_test.cpp
  DEPS scanstation::mesh scanstation::io scanstation_test_support)
