scanstation_test(NAME body_test SOURCES section_test.cpp DEPS scanstation::body scanstation::io)
