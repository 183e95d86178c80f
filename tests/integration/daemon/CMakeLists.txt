# Black-box tests of scanstationd: the real binary on a free loopback port, with a data folder
# of its own, replaying a recording of the fast test rig that is synthesised once, at build time.
find_package(SQLite3 REQUIRED)
find_package(TinyGLTF REQUIRED)

set(DAEMON_RECORDING ${CMAKE_CURRENT_BINARY_DIR}/recording)
add_custom_command(OUTPUT ${DAEMON_RECORDING}/manifest.json
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${DAEMON_RECORDING}
  COMMAND $<TARGET_FILE:scanstation> synth --body ${PROJECT_SOURCE_DIR}/tests/data/bodies/mh_male_average/body.obj
    --rig ${PROJECT_SOURCE_DIR}/config/rigs/tc2-12-test.toml --out ${DAEMON_RECORDING} --seed 7 > /dev/null
  DEPENDS scanstation ${PROJECT_SOURCE_DIR}/config/rigs/tc2-12-test.toml
  COMMENT "Synthesising the daemon tests' recording (test rig)")
add_custom_target(daemon_test_recording DEPENDS ${DAEMON_RECORDING}/manifest.json)

scanstation_test(NAME daemon_test
  SOURCES openapi_schema.cpp daemon_fixture.cpp daemon_flow_test.cpp daemon_requests_test.cpp
    daemon_lifecycle_test.cpp daemon_systemd_test.cpp daemon_garment_test.cpp daemon_share_test.cpp daemon_privacy_test.cpp
    openapi_test.cpp
  DEPS scanstation::server scanstation_test_support scanstation_daemon_support scanstation_drawn_sketches SQLite::SQLite3
    TinyGLTF::TinyGLTF)
target_compile_definitions(daemon_test PRIVATE SCANSTATION_DAEMON_RECORDING="${DAEMON_RECORDING}")
add_dependencies(daemon_test daemon_test_recording)

# The daemon as an attacker would try it (raw sockets, loopback only): ctest -L hostile.
scanstation_test(NAME daemon_hostile_test LABEL hostile
  SOURCES openapi_schema.cpp daemon_fixture.cpp daemon_hostile_test.cpp
  DEPS scanstation::server scanstation_test_support scanstation_daemon_support SQLite::SQLite3)
target_compile_definitions(daemon_hostile_test PRIVATE SCANSTATION_DAEMON_RECORDING="${DAEMON_RECORDING}")
add_dependencies(daemon_hostile_test daemon_test_recording)
