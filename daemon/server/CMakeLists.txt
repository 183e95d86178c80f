# scanstationd's parts: config, store, the scan state machine and its worker, the HTTP API
# and event stream, systemd. httplib, SQLite and libsystemd each stay inside one .cpp.
find_package(PkgConfig REQUIRED)
find_package(SQLite3 REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# The body and garments as export scenes, also for the command-line tool (without the server).
scanstation_module(NAME dressing
  SOURCES src/body_glb.cpp src/dressing.cpp
  PUBLIC_DEPS scanstation::body scanstation::garment scanstation::io)
scanstation_module(NAME server
  SOURCES src/config.cpp src/scan_record.cpp src/store.cpp src/event_bus.cpp src/access.cpp
    src/scan_service.cpp src/garment_service.cpp src/http_api.cpp src/share_links.cpp src/share_page.cpp src/systemd.cpp
  PUBLIC_DEPS scanstation::pipeline scanstation::body scanstation::dressing
  PRIVATE_DEPS scanstation::common scanstation::garment tomlplusplus::tomlplusplus SQLite::SQLite3 PkgConfig::HTTPLIB PkgConfig::SYSTEMD
    spdlog::spdlog)
target_compile_definitions(scanstation_server PRIVATE SCANSTATION_VERSION="${PROJECT_VERSION}")
