# Black-box tests of the scanstation command-line tool: they run the real binary.
scanstation_test(NAME cli_test SOURCES cli_test.cpp DEPS scanstation::io scanstation::garment)
target_compile_definitions(cli_test PRIVATE SCANSTATION_CLI="$<TARGET_FILE:scanstation>")
add_dependencies(cli_test scanstation)
