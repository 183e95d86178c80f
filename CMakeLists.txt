cmake_minimum_required(VERSION 3.25)
project(scanstation VERSION 0.1.0 LANGUAGES CXX C)

# C++23 for std::expected (libstdc++ 12 ships it): errors are values, see docs/errors.md.
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SCANSTATION_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SCANSTATION_BENCHMARKS "Build the benchmark target" ON)
option(SCANSTATION_TESTS "Build the unit and integration tests" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

include(cmake/compiler_cache.cmake)
include(cmake/warnings.cmake)
include(cmake/sanitizers.cmake)
include(cmake/module.cmake)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(spdlog 1.10 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

# The module graph of DESIGN.md: each library links only along its arrows.
add_subdirectory(core/common)
add_subdirectory(core/mesh)
add_subdirectory(core/rig)
add_subdirectory(core/io)
add_subdirectory(core/scan)
add_subdirectory(core/fusion)
add_subdirectory(core/body)
add_subdirectory(core/garment)
add_subdirectory(drivers)
add_subdirectory(simulators)
add_subdirectory(daemon)

if(SCANSTATION_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  add_subdirectory(ui)
  # The benchmarks use the tests' fixtures (scans of known truth).
  if(SCANSTATION_BENCHMARKS)
    add_subdirectory(tests/bench)
  endif()
endif()
