# Benchmarks: run by scripts/bench.sh, never by the unit tests.
find_package(benchmark REQUIRED)
add_executable(scanstation_bench synth_bench.cpp)
target_link_libraries(scanstation_bench PRIVATE scanstation::synth benchmark::benchmark scanstation_warnings)
target_compile_definitions(scanstation_bench PRIVATE SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The cloud pipeline against the textbook one on PCL (the only place PCL is used: the baseline).
find_package(PCL 1.13 REQUIRED COMPONENTS common filters features search kdtree)
add_executable(scanstation_cloud_bench cloud_bench.cpp)
target_include_directories(scanstation_cloud_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(scanstation_cloud_bench PRIVATE ${PCL_DEFINITIONS} SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(scanstation_cloud_bench PRIVATE scanstation_scan_fixtures scanstation::io benchmark::benchmark
  ${PCL_LIBRARIES} scanstation_warnings)

# PCL's Poisson: the textbook surface to compare ours against, as a library for the benchmarks.
find_package(PCL 1.13 REQUIRED COMPONENTS common surface)
add_library(scanstation_poisson_baseline STATIC poisson_baseline.cpp)
target_include_directories(scanstation_poisson_baseline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(scanstation_poisson_baseline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(scanstation_poisson_baseline PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(scanstation_poisson_baseline PUBLIC scanstation::mesh PRIVATE ${PCL_LIBRARIES} scanstation_warnings)

# The semantic body against PCL's Poisson on the same fused cloud.
add_executable(scanstation_body_bench body_bench.cpp)
target_compile_definitions(scanstation_body_bench PRIVATE SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(scanstation_body_bench PRIVATE scanstation_scan_fixtures scanstation_poisson_baseline scanstation::body
  scanstation::io benchmark::benchmark scanstation_warnings)

# Garment mesh refinement: HC smoothing and Loop subdivision of a garment-sized sleeve.
add_executable(scanstation_refinement_bench refinement_bench.cpp)
target_include_directories(scanstation_refinement_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/mesh)
target_link_libraries(scanstation_refinement_bench PRIVATE scanstation::mesh benchmark::benchmark scanstation_warnings)

# The garment library and sketched garments on a default body: pattern, refinement, penetration.
add_executable(scanstation_garment_bench garment_bench.cpp)
target_compile_definitions(scanstation_garment_bench PRIVATE SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(scanstation_garment_bench PRIVATE scanstation::garment scanstation::dressing scanstation_fitting_bodies scanstation_drawn_sketches benchmark::benchmark
  scanstation_warnings)

# scanstationd under load while it processes a scan (the daemon tests' recording by default).
add_executable(scanstation_daemon_bench daemon_bench.cpp)
target_link_libraries(scanstation_daemon_bench PRIVATE scanstation_daemon_support scanstation_warnings)
# Built by tests/integration/daemon (daemon_test_recording).
target_compile_definitions(scanstation_daemon_bench PRIVATE
  SCANSTATION_DAEMON_RECORDING="${CMAKE_BINARY_DIR}/tests/integration/daemon/recording")
add_dependencies(scanstation_daemon_bench daemon_test_recording)
