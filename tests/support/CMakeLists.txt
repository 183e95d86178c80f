# Helpers shared by the unit tests: a small, valid recording of the test rig, temp folders, an
# assertion on error values, and closed meshes of known shape.
add_library(scanstation_test_support STATIC test_recording.cpp test_meshes.cpp)
target_include_directories(scanstation_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scanstation_test_support PUBLIC scanstation::io GTest::gtest PRIVATE scanstation_warnings)
# The repository root, for config/rigs/tc2-12-test.toml.
get_filename_component(SCANSTATION_TEST_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
target_compile_definitions(scanstation_test_support PRIVATE SCANSTATION_SOURCE_DIR="${SCANSTATION_TEST_ROOT}")

# Scans synthesised straight into memory (no PNG round trip) and their ground-truth checks:
# for the cloud's accuracy tests and benchmark.
add_library(scanstation_scan_fixtures STATIC scan_fixtures.cpp)
target_include_directories(scanstation_scan_fixtures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scanstation_scan_fixtures PUBLIC scanstation::synth scanstation::fusion PRIVATE scanstation_warnings)

# The real scanstationd as a child process, and a client of its event stream: for the daemon's
# tests and its load benchmark.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(scanstation_daemon_support STATIC daemon_process.cpp)
target_include_directories(scanstation_daemon_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(SQLite3 REQUIRED)
target_link_libraries(scanstation_daemon_support PUBLIC scanstation::common PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE scanstation::server SQLite::SQLite3 scanstation_warnings)
target_compile_definitions(scanstation_daemon_support PRIVATE SCANSTATION_SOURCE_DIR="${SCANSTATION_TEST_ROOT}"
  SCANSTATIOND="$<TARGET_FILE:scanstationd>")
add_dependencies(scanstation_daemon_support scanstationd)

# Hand-drawn garment sketches round a body: for the sketched garments' tests and benchmark.
add_library(scanstation_drawn_sketches STATIC drawn_sketches.cpp)
target_include_directories(scanstation_drawn_sketches PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scanstation_drawn_sketches PUBLIC scanstation::garment PRIVATE scanstation_warnings)

# The semantic bodies garments are fitted to, from the shipped meshes and from scans of them: for
# the garment tests and benchmark.
add_library(scanstation_fitting_bodies STATIC fitting_bodies.cpp)
target_include_directories(scanstation_fitting_bodies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scanstation_fitting_bodies PUBLIC scanstation::garment scanstation::body
  PRIVATE scanstation_scan_fixtures scanstation::io scanstation::rig scanstation_warnings)
target_compile_definitions(scanstation_fitting_bodies PRIVATE SCANSTATION_SOURCE_DIR="${SCANSTATION_TEST_ROOT}")
