include(GoogleTest)

# scanstation_test(NAME <name> SOURCES ... DEPS ... [LABEL <label>]): one GoogleTest executable, its
# cases registered with CTest one by one (with the label, if given: `ctest -L hostile`). Test data
# is found through SCANSTATION_SOURCE_DIR.
function(scanstation_test)
  cmake_parse_arguments(T "" "NAME;LABEL" "SOURCES;DEPS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main scanstation_warnings)
  target_compile_definitions(${T_NAME} PRIVATE SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(T_LABEL)
    gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 30 NO_PRETTY_VALUES PROPERTIES LABELS ${T_LABEL})
  else()
    gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 30 NO_PRETTY_VALUES)
  endif()
endfunction()

# scanstation_umockdev_test(NAME <name> SOURCES ... DEPS ... [SERIAL]): a GoogleTest executable against
# devices that umockdev emulates (an LD_PRELOAD fake of /dev, /sys and ioctls); its main runs it
# under umockdev-wrapper. Each case is skipped (exit code 77), never passed, where umockdev is
# missing; where its headers are missing the test cannot be built, and a stand-in says so.
# SERIAL: its cases run alone (they measure real-time latencies, which a test beside them skews).
find_package(PkgConfig REQUIRED)
pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
function(scanstation_umockdev_test)
  cmake_parse_arguments(T "SERIAL" "NAME" "SOURCES;DEPS" ${ARGN})
  if(NOT UMOCKDEV_FOUND)
    add_test(NAME ${T_NAME} COMMAND sh -c "echo '${T_NAME}: libumockdev-dev is not installed (scripts/setup.sh installs it)'; exit 77")
    set_tests_properties(${T_NAME} PROPERTIES SKIP_RETURN_CODE 77)
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES} ${PROJECT_SOURCE_DIR}/tests/support/umockdev_main.cpp)
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} PkgConfig::UMOCKDEV GTest::gtest scanstation_warnings)
  target_compile_definitions(${T_NAME} PRIVATE SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 30 NO_PRETTY_VALUES PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL ${T_SERIAL})
endfunction()

# scanstation_emulated_device(NAME <library> SOURCES ...): a device that umockdev emulates, for
# the tests of its driver and for the hardware rig's end-to-end test (nothing where umockdev's
# headers are missing: the tests that use it are stand-ins then).
function(scanstation_emulated_device)
  cmake_parse_arguments(D "" "NAME" "SOURCES" ${ARGN})
  if(NOT UMOCKDEV_FOUND)
    return()
  endif()
  add_library(${D_NAME} STATIC ${D_SOURCES})
  target_include_directories(${D_NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${D_NAME} PUBLIC scanstation::common PkgConfig::UMOCKDEV PRIVATE scanstation_warnings)
endfunction()

add_subdirectory(unit/common)
add_subdirectory(unit/rig)
add_subdirectory(unit/synth)
add_subdirectory(unit/cli)
add_subdirectory(support)
add_subdirectory(unit/io)
add_subdirectory(unit/drivers)
add_subdirectory(unit/simulators)
add_subdirectory(unit/mesh)
add_subdirectory(unit/fusion)
add_subdirectory(unit/scan)
add_subdirectory(unit/body)
add_subdirectory(unit/body_scan)
add_subdirectory(unit/garment)
add_subdirectory(unit/server)
add_subdirectory(unit/fuzz_regressions)
add_subdirectory(integration/daemon)
add_subdirectory(integration/drivers/v4l2)
add_subdirectory(integration/drivers/usb)
add_subdirectory(integration/drivers/gpio)
add_subdirectory(integration/drivers/hardware)
add_subdirectory(systemd)
