scanstation_test(NAME scan_test SOURCES scan_test.cpp DEPS scanstation::scan)
