scanstation_test(NAME body_scan_test SOURCES body_scan_test.cpp DEPS scanstation_scan_fixtures scanstation::body scanstation::io)
