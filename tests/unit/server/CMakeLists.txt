scanstation_test(NAME server_test SOURCES config_test.cpp DEPS scanstation::server scanstation_test_support)
