# scanstationd's parts: config, store, the scan state machine and its worker, the HTTP API
# and event streams, systemd. libmicrohttpd, SQLite and libsystemd each stay inside one .cpp.
find_package(PkgConfig REQUIRED)
find_package(SQLite3 REQUIRED)
pkg_check_modules(MICROHTTPD REQUIRED IMPORTED_TARGET libmicrohttpd)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# libsodium decodes the station key and wipes the secrets read from credentials (credentials.cpp).
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
# Encryption at rest (libsodium inside its .cpp): a module of its own, so that its tests link
# only it and common, not the geometry behind the server.
scanstation_module(NAME vault
  SOURCES src/scan_vault.cpp
  PUBLIC_DEPS scanstation::common
  PRIVATE_DEPS PkgConfig::SODIUM)
# The body and garments as export scenes, also for the command-line tool (without the server).
scanstation_module(NAME dressing
  SOURCES src/body_glb.cpp src/dressing.cpp
  PUBLIC_DEPS scanstation::body scanstation::garment scanstation::io)
scanstation_module(NAME server
  SOURCES src/config.cpp src/scan_record.cpp src/store.cpp src/event_bus.cpp src/access.cpp
    src/scan_service.cpp src/garment_service.cpp src/api_requests.cpp src/route_path.cpp src/web_security.cpp src/static_files.cpp
    src/http_server.cpp src/http_api.cpp src/share_links.cpp src/share_page.cpp src/systemd.cpp src/credentials.cpp
  PUBLIC_DEPS scanstation::pipeline scanstation::body scanstation::dressing scanstation::vault
  PRIVATE_DEPS scanstation::common scanstation::garment tomlplusplus::tomlplusplus SQLite::SQLite3 PkgConfig::MICROHTTPD PkgConfig::SYSTEMD PkgConfig::SODIUM
    spdlog::spdlog)
target_compile_definitions(scanstation_server PRIVATE SCANSTATION_VERSION="${PROJECT_VERSION}")
