#pragma once
// scanstationd's configuration (TOML, config/scanstation.toml documents every key). Unknown
// keys and bad values are refused when the daemon starts, naming the key; paths in the file
// are relative to the file's own folder, paths on the command line to the working folder.

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "scanstation/common/error.hpp"

namespace scanstation::server {

struct ListenAddress {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (the daemon prints the one it got)
};

struct DaemonConfig {
  ListenAddress listen;
  // Whether machines on the network may use the API and the UI (an operator's desk elsewhere).
  // Off: from any address but the station's own, only download links answer.
  bool apiFromNetwork = false;
  std::size_t maxRequestBytes = 4 << 20;  // a sketch of 100,000 points with times and pressures
  std::filesystem::path uiFolder;           // served at /
  std::filesystem::path dataFolder;         // the store: scans.db and scans/<id>/
  std::chrono::seconds retention{24 * 3600};  // customer scans older than this are deleted
  std::string rigBackend;                   // sim:RECORDING[?faults], or hardware:STATION_WIRING
  std::optional<std::filesystem::path> rigDefinition;  // must agree with the rig's own, if given
  std::optional<std::filesystem::path> fieldRecordings;  // where every scan is also kept as a recording
  std::chrono::milliseconds frameTimeout{500};
  std::string operatorToken;                // Authorization: Bearer <token> for /api/v1/operator/
  // The station's name or address on the shop's network, which customers' phones reach it at:
  // download links (a QR code on the screen) are on when it is set.
  std::string shareHost;
  std::chrono::seconds shareLinkLifetime{15 * 60};
  std::string logLevel = "info";
};

// What the command line overrides (already relative to the working folder).
struct ConfigOverrides {
  std::optional<std::string> listen;
  std::optional<std::filesystem::path> dataFolder;
  std::optional<std::string> rigBackend;
};

Result<ListenAddress> parseListenAddress(std::string_view text);
// localhost, 127.x.x.x, ::1 (also as ::ffff:127.x.x.x): the station itself.
bool isLoopback(std::string_view host);

Result<DaemonConfig> parseConfig(std::string_view text, const std::filesystem::path& source);
Result<DaemonConfig> loadConfig(const std::filesystem::path& file, const ConfigOverrides& overrides);

}  // namespace scanstation::server
