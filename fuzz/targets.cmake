# The parsers' feed functions (targets.cpp), one library for both the fuzzers (fuzz/, clang) and
# the regression test that replays their corpora (tests/unit/fuzz_regressions, the normal build).
#
# scanstationd's config parser is compiled in from daemon/server/src/config.cpp alone: linking
# scanstation::server would build the whole daemon (httplib, SQLite, the pipeline, every stage)
# for one TOML reader. A module of its own for config.cpp would let this link it instead; a target
# that links scanstation::server must take config.cpp out of here (its symbols would be defined twice).
if(NOT TARGET scanstation_fuzz_targets)
  add_library(scanstation_fuzz_targets STATIC ${CMAKE_CURRENT_LIST_DIR}/targets.cpp
    ${PROJECT_SOURCE_DIR}/daemon/server/src/config.cpp)
  target_include_directories(scanstation_fuzz_targets PUBLIC ${CMAKE_CURRENT_LIST_DIR}
    PRIVATE ${PROJECT_SOURCE_DIR}/daemon/server/include)
  target_link_libraries(scanstation_fuzz_targets
    PRIVATE scanstation::garment scanstation::body scanstation::io scanstation::rig scanstation::hardware scanstation::usb
      scanstation::replay scanstation::common tomlplusplus::tomlplusplus scanstation_warnings)
  # The station wirings' rig files are found beside config/stations/ (feedStationWiring).
  target_compile_definitions(scanstation_fuzz_targets PRIVATE SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
