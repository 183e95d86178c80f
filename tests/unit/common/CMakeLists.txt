scanstation_test(NAME common_test SOURCES files_test.cpp private_files_test.cpp DEPS scanstation::common)
