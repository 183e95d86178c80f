# Benchmarks: run by scripts/bench.sh, never by the unit tests.
find_package(benchmark REQUIRED)
add_executable(scanstation_bench synth_bench.cpp)
target_link_libraries(scanstation_bench PRIVATE scanstation::synth benchmark::benchmark scanstation_warnings)
target_compile_definitions(scanstation_bench PRIVATE SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
