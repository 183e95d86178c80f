# libFuzzer targets for every parser of outside input (docs/fuzzing.md). Built with
# -DSCANSTATION_FUZZ=ON by clang in a build folder of its own (scripts/fuzz.sh: build-fuzz):
# `cmake --build build-fuzz --target fuzz_all` builds the fuzzers and only the libraries they link.
# The tests would link the instrumented libraries without the sanitizers' runtimes.
if(SCANSTATION_TESTS)
  message(FATAL_ERROR "SCANSTATION_FUZZ builds in a folder of its own: configure it with -DSCANSTATION_TESTS=OFF")
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SCANSTATION_FUZZ needs clang's libFuzzer, not ${CMAKE_CXX_COMPILER_ID}: configure with "
    "-DCMAKE_C_COMPILER=clang-16 -DCMAKE_CXX_COMPILER=clang++-16 (scripts/fuzz.sh does)")
endif()

set(SCANSTATION_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# As OSS-Fuzz builds: -O1 and line tables (symbolised stack traces), whatever the build type says;
# about a quarter less compile time than -O2 -g under the sanitizers, which matters for the CI step.
set(SCANSTATION_FUZZ_CODE -O1 -gline-tables-only)
# cmake/warnings.cmake names GCC's -Wno-restrict, which clang does not know.
set(SCANSTATION_FUZZ_WARNINGS -Wno-unknown-warning-option)
# libstdc++ 12's <expected> asks for __cpp_concepts >= 202002L (P0848, conditionally trivial
# special members): clang 16 implements P0848 but still reports 201907L (clang 19 reports 202002L).
if(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 16)
  message(FATAL_ERROR "SCANSTATION_FUZZ needs clang 16 or later for libstdc++'s std::expected (found ${CMAKE_CXX_COMPILER_VERSION})")
elseif(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 19)
  set(SCANSTATION_FUZZ_EXPECTED -D__cpp_concepts=202002L -Wno-macro-redefined)
endif()

include(targets.cmake)

# The project's libraries that `target` links, itself included, through every PRIVATE and PUBLIC
# dependency (imported and interface libraries compile nothing, so they are left out).
function(scanstation_fuzz_libraries_of out target)
  set(pending ${target})
  set(found)
  while(pending)
    list(POP_FRONT pending name)
    if(NOT TARGET ${name})
      continue()
    endif()
    get_target_property(aliased ${name} ALIASED_TARGET)
    if(aliased)
      set(name ${aliased})
    endif()
    get_target_property(imported ${name} IMPORTED)
    get_target_property(type ${name} TYPE)
    if(name IN_LIST found OR imported OR type STREQUAL "INTERFACE_LIBRARY")
      continue()
    endif()
    list(APPEND found ${name})
    get_target_property(deps ${name} LINK_LIBRARIES)
    if(deps)
      list(APPEND pending ${deps})
    endif()
  endwhile()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

# Every library under the fuzzers gets coverage instrumentation and the sanitizers (its own
# sources only: the system's libraries, libpng or toml++'s compiled parts, are not instrumented).
scanstation_fuzz_libraries_of(SCANSTATION_FUZZ_LIBRARIES scanstation_fuzz_targets)
foreach(library IN LISTS SCANSTATION_FUZZ_LIBRARIES)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link ${SCANSTATION_FUZZ_SANITIZERS} ${SCANSTATION_FUZZ_CODE}
    ${SCANSTATION_FUZZ_EXPECTED} ${SCANSTATION_FUZZ_WARNINGS})
endforeach()

add_custom_target(fuzz_all)

# scanstation_fuzzer(NAME): NAME_fuzzer.cpp as the executable fuzz/NAME_fuzzer of the build
# folder, part of fuzz_all. Its feed function is in targets.cpp (listed in targets()), its seeds
# in corpus/NAME/, its dictionary, if any, dict/NAME.dict, its regressions regressions/NAME/.
function(scanstation_fuzzer NAME)
  add_executable(${NAME}_fuzzer ${NAME}_fuzzer.cpp)
  target_link_libraries(${NAME}_fuzzer PRIVATE scanstation_fuzz_targets scanstation_warnings)
  target_compile_options(${NAME}_fuzzer PRIVATE -fsanitize=fuzzer ${SCANSTATION_FUZZ_SANITIZERS} ${SCANSTATION_FUZZ_CODE}
    ${SCANSTATION_FUZZ_EXPECTED} ${SCANSTATION_FUZZ_WARNINGS})
  target_link_options(${NAME}_fuzzer PRIVATE -fsanitize=fuzzer ${SCANSTATION_FUZZ_SANITIZERS})
  set_target_properties(${NAME}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzz_all ${NAME}_fuzzer)
endfunction()

# One line per target (and its feed function in targets.cpp, and its libraries in targets.cmake).
scanstation_fuzzer(sketch)
scanstation_fuzzer(recording_manifest)
scanstation_fuzzer(cloud_ply)
scanstation_fuzzer(obj)
scanstation_fuzzer(png)
scanstation_fuzzer(rig_toml)
scanstation_fuzzer(station_wiring)
scanstation_fuzzer(daemon_config)
scanstation_fuzzer(head_controller_reply)
scanstation_fuzzer(labelled_mesh_ply)
scanstation_fuzzer(semantic_json)
scanstation_fuzzer(measurements_json)
scanstation_fuzzer(garment_json)
scanstation_fuzzer(level_of_detail)
scanstation_fuzzer(sim_rig_address)
