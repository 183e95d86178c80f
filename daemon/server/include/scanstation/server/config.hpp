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

// The download links' listener, the only one that answers the shop's network: GET /share/ only,
// over HTTPS (its own TLS, or a reverse proxy's on this machine).
struct DownloadsConfig {
  std::optional<ListenAddress> listen;                  // none: no download links
  std::string publicUrl;                                // https://HOST[:PORT], as customers' phones reach it
  std::optional<std::filesystem::path> tlsCertificate;  // PEM; with tlsKey, the listener speaks TLS
  std::optional<std::filesystem::path> tlsKey;          // PEM; mode 0600, or the credential "tls-key"
  std::chrono::seconds linkLifetime{15 * 60};
  std::size_t linksPerScan = 3;  // live at once; another ends the oldest

  bool enabled() const { return listen.has_value(); }
};

struct DaemonConfig {
  ListenAddress listen;                   // the kiosk's: a loopback address
  std::size_t maxRequestBytes = 4 << 20;  // a sketch of 100,000 points with times and pressures
  std::filesystem::path uiFolder;         // served at /
  std::filesystem::path dataFolder;       // the store: scans.db and scans/<id>/ (sealed)
  // Outside systemd, the file (mode 0600) of the station key that wraps every scan's key; under
  // systemd the credential "station-key" instead.
  std::optional<std::filesystem::path> stationKeyFile;
  // Where plaintext work in progress lives: a tmpfs or ramfs folder; none: $RUNTIME_DIRECTORY, else
  // /dev/shm/scanstation-<uid>.
  std::optional<std::filesystem::path> workFolder;
  std::chrono::seconds retention{24 * 3600};              // customer scans older than this are deleted
  std::chrono::seconds auditRetention{90LL * 24 * 3600};  // audit entries older than this are deleted
  std::string rigBackend;                                 // sim:RECORDING[?faults], or hardware:STATION_WIRING
  std::optional<std::filesystem::path> rigDefinition;     // must agree with the rig's own, if given
  // Whether the raw frames of customers who gave the separate field-recording consent are kept, in
  // their scan's folder (deleted with it): regression data for the simulated rig.
  bool fieldRecordings = false;
  std::chrono::milliseconds frameTimeout{500};
  // Outside systemd, the file (mode 0600) of the operator's token (Authorization: Bearer <token> for
  // /api/v1/operator/); under systemd the credential "operator-token" instead.
  std::optional<std::filesystem::path> operatorTokenFile;
  DownloadsConfig downloads;
  std::string logLevel = "info";
};

// What the command line overrides (already relative to the working folder).
struct ConfigOverrides {
  std::optional<std::string> listen;
  std::optional<std::filesystem::path> dataFolder;
  std::optional<std::string> rigBackend;
};

Result<ListenAddress> parseListenAddress(std::string_view text);
// localhost, 127.x.x.x, ::1 (also as ::ffff:127.x.x.x, or [::1] as a listen address writes it): the station itself.
bool isLoopback(std::string_view host);

Result<DaemonConfig> parseConfig(std::string_view text, const std::filesystem::path& source);
Result<DaemonConfig> loadConfig(const std::filesystem::path& file, const ConfigOverrides& overrides);

}  // namespace scanstation::server
