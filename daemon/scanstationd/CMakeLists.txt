# The station's daemon. CLI11 is costly to compile, so it stays in main.cpp alone.
add_executable(scanstationd main.cpp)
target_link_libraries(scanstationd PRIVATE scanstation::server CLI11::CLI11 spdlog::spdlog scanstation_warnings)
