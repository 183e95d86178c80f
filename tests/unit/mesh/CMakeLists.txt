scanstation_test(NAME mesh_test SOURCES mesh_distance_test.cpp DEPS scanstation::mesh scanstation::io)
