find_package(SQLite3 REQUIRED)
scanstation_test(NAME server_test SOURCES config_test.cpp store_test.cpp store_privacy_test.cpp store_encryption_test.cpp scan_service_test.cpp share_links_test.cpp
  web_security_test.cpp DEPS scanstation::server scanstation_test_support SQLite::SQLite3)
scanstation_test(NAME credentials_test SOURCES credentials_test.cpp DEPS scanstation::server)
# Encryption at rest alone: the vault module, without the server's geometry.
scanstation_test(NAME scan_vault_test SOURCES scan_vault_test.cpp DEPS scanstation::vault scanstation_test_support)
