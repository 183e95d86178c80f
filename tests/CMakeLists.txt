include(GoogleTest)

# scanstation_test(NAME <name> SOURCES ... DEPS ...): one GoogleTest executable, its cases
# registered with CTest one by one. Test data is found through SCANSTATION_SOURCE_DIR.
function(scanstation_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main scanstation_warnings)
  target_compile_definitions(${T_NAME} PRIVATE SCANSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 30 NO_PRETTY_VALUES)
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
