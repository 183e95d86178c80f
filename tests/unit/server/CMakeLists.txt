find_package(SQLite3 REQUIRED)
scanstation_test(NAME server_test SOURCES config_test.cpp store_test.cpp store_privacy_test.cpp scan_service_test.cpp share_links_test.cpp DEPS scanstation::server scanstation_test_support SQLite::SQLite3)
