// The daemon's config: relative paths taken from the file's folder (the rig's recording too,
// inside its sim: address), defaults for what the file leaves out, the listen address's forms,
// the kiosk's listener on loopback only, and the download links' own listener, over HTTPS only.

#include <gtest/gtest.h>

#include <fstream>

#include "scanstation/server/config.hpp"
#include "test_recording.hpp"

namespace scanstation::server {
namespace {

constexpr const char* kMinimal = R"(
[server]
ui = "../ui"
[store]
data = "data"
[rig]
backend = "sim:../recordings/demo?pace=real&timeout=back-mid:0"
definition = "rigs/tc2-12.toml"
[access]
operator_token_file = "operator-token"
)";

TEST(DaemonConfig, RelativePathsAreTakenFromTheFilesFolder) {
  const auto config = parseConfig(kMinimal, "/etc/scanstation/scanstation.toml").value();
  EXPECT_EQ(config.uiFolder, "/etc/ui");
  EXPECT_EQ(config.dataFolder, "/etc/scanstation/data");
  EXPECT_EQ(config.rigBackend, "sim:/etc/recordings/demo?pace=real&timeout=back-mid:0");
  EXPECT_EQ(config.rigDefinition, std::filesystem::path("/etc/scanstation/rigs/tc2-12.toml"));
}

TEST(DaemonConfig, WhatTheFileLeavesOutHasItsDefault) {
  const auto config = parseConfig(kMinimal, "/etc/scanstation/scanstation.toml").value();
  EXPECT_EQ(config.listen.host, "127.0.0.1") << "loopback unless configured otherwise";
  EXPECT_EQ(config.listen.port, 8080);
  EXPECT_EQ(config.retention, std::chrono::hours(24));
  EXPECT_EQ(config.frameTimeout, std::chrono::milliseconds(500));
  EXPECT_EQ(config.maxRequestBytes, 4u << 20) << "room for a sketch of 100,000 points";
}

TEST(DaemonConfig, AnAbsoluteSimulatedRecordingStaysAsItIs) {
  std::string text = kMinimal;
  text.replace(text.find("sim:../recordings/demo"), 22, "sim:/srv/demo");
  EXPECT_EQ(parseConfig(text, "/etc/scanstation/scanstation.toml").value().rigBackend,
            "sim:/srv/demo?pace=real&timeout=back-mid:0");
}

TEST(DaemonConfig, TheHardwareRigsWiringAndTheFieldRecordingsAreTakenFromTheFilesFolder) {
  std::string text = kMinimal;
  text.replace(text.find("sim:../recordings/demo?pace=real&timeout=back-mid:0"), 51, "hardware:stations/booth.toml");
  text.insert(text.find("definition ="), "field_recordings = true\n");
  const auto config = parseConfig(text, "/etc/scanstation/scanstation.toml");
  ASSERT_TRUE(config) << config.error().message;
  EXPECT_EQ(config->rigBackend, "hardware:/etc/scanstation/stations/booth.toml");
  EXPECT_TRUE(config->fieldRecordings);
  EXPECT_FALSE(parseConfig(kMinimal, "/etc/scanstation/scanstation.toml")->fieldRecordings) << "off unless set";
  for (const char* backend : {"hardware", "hardware:", "sim:", "usb:/dev/x"}) {
    std::string bad = kMinimal;
    bad.replace(bad.find("sim:../recordings/demo?pace=real&timeout=back-mid:0"), 51, backend);
    const auto refused = parseConfig(bad, "/etc/scanstation/scanstation.toml");
    ASSERT_FALSE(refused) << backend;
    EXPECT_NE(
        refused.error().message.find("rig.backend: '" + std::string(backend) + "': expected sim:RECORDING_FOLDER"),
        std::string::npos)
        << refused.error().message;
  }
}

TEST(DaemonConfig, TheStationKeyFileAndTheWorkFolderAreOptionalPathsOfTheStore) {
  const auto plain = parseConfig(kMinimal, "/etc/scanstation/scanstation.toml").value();
  EXPECT_FALSE(plain.stationKeyFile) << "under systemd the credential station-key instead";
  EXPECT_FALSE(plain.workFolder) << "$RUNTIME_DIRECTORY or /dev/shm by default";
  std::string named = kMinimal;
  named.replace(named.find("data = \"data\""), 13,
                "data = \"data\"\nstation_key_file = \"station-key\"\nwork = \"/run/scan\"");
  const auto config = parseConfig(named, "/etc/scanstation/scanstation.toml").value();
  EXPECT_EQ(config.stationKeyFile, std::filesystem::path("/etc/scanstation/station-key"));
  EXPECT_EQ(config.workFolder, std::filesystem::path("/run/scan"));
}

TEST(DaemonConfig, DownloadLinksAreOffUnlessConfiguredAndThenOverHttps) {
  const auto plain = parseConfig(kMinimal, "/etc/scanstation/scanstation.toml").value();
  EXPECT_FALSE(plain.downloads.enabled());
  EXPECT_EQ(plain.downloads.linkLifetime, std::chrono::minutes(15));
  EXPECT_EQ(plain.downloads.linksPerScan, 3u);
  EXPECT_EQ(plain.operatorTokenFile, std::filesystem::path("/etc/scanstation/operator-token"));
  const auto shared =
      parseConfig(std::string(kMinimal) +
                      "[downloads]\nlisten = \"0.0.0.0:8443\"\npublic_url = \"https://booth-2.local:8443\"\n"
                      "tls_certificate = \"tls/booth.crt\"\ntls_key = \"tls/booth.key\"\nlink_seconds = 60\n",
                  "/etc/scanstation/scanstation.toml")
          .value();
  EXPECT_TRUE(shared.downloads.enabled());
  EXPECT_EQ(shared.downloads.listen->port, 8443);
  EXPECT_EQ(shared.downloads.publicUrl, "https://booth-2.local:8443");
  EXPECT_EQ(shared.downloads.tlsKey, std::filesystem::path("/etc/scanstation/tls/booth.key"));
  EXPECT_EQ(shared.downloads.linkLifetime, std::chrono::seconds(60));
}

TEST(DaemonConfig, ADownloadsUrlIsHttpsAndBadValuesAreRefusedByName) {
  for (const auto& [line, expected] : std::vector<std::pair<std::string, std::string>>{
           {"public_url = \"http://192.168.1.20\"",
            "downloads.public_url: 'http://192.168.1.20': expected https://HOST"},
           {"public_url = \"https://booth 2\"", "downloads.public_url: 'https://booth 2': expected https://HOST"},
           {"public_url = \"https://booth-2.local/share\"",
            "downloads.public_url: 'https://booth-2.local/share': expected https://HOST"},
           {"public_url = \"\"", "downloads.public_url: expected a non-empty string"},
           {"link_seconds = 0", "downloads.link_seconds: 0 is out of range [30, 3600]"},
           {"link_seconds = 86400", "downloads.link_seconds: 86400 is out of range [30, 3600]"},
           {"links_per_scan = 0", "downloads.links_per_scan: 0 is out of range [1, 10]"},
           {"share_host = \"booth-2.local\"", "downloads.share_host: removed: set [downloads] listen and public_url"},
           {"shared = true",
            "downloads.shared: unknown key (downloads has link_seconds, links_per_scan, listen, public_url, "
            "tls_certificate, tls_key)"}}) {
    const auto config = parseConfig(std::string(kMinimal) + "[downloads]\n" + line + "\n", "/etc/scanstation.toml");
    ASSERT_FALSE(config) << line;
    EXPECT_NE(config.error().message.find(expected), std::string::npos) << config.error().message;
    EXPECT_NE(config.error().message.find("/etc/scanstation.toml:"), std::string::npos)
        << "where: " << config.error().message;
  }
  // Keys of earlier versions say what replaced them.
  const std::string inServer = std::string(kMinimal).replace(1, 9, "[server]\napi_from_network = true\n");
  std::string inAccess = kMinimal;
  inAccess.replace(inAccess.find("operator_token_file = \"operator-token\""), 38,
                   "operator_token = \"a-token-in-the-config\"");
  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {inServer, "server.api_from_network: removed: the kiosk's listener answers the station's own screen only"},
           {inAccess, "access.operator_token: removed: the token is a secret"}}) {
    const auto config = parseConfig(text, "/etc/s.toml");
    ASSERT_FALSE(config) << text;
    EXPECT_NE(config.error().message.find(expected), std::string::npos) << config.error().message;
  }
}

// What only the whole file can say: the kiosk's listener is the station's own, and download links
// are never plain HTTP on the network.
TEST(DaemonConfig, TheKioskListensOnLoopbackAndLinksAreNeverPlainOnTheNetwork) {
  test::TempFolder folder;
  const auto load = [&](const std::string& listen, const std::string& downloads) {
    const auto file = folder.path() / "scanstation.toml";
    std::string text = kMinimal;
    text.replace(1, 9, "[server]\nlisten = \"" + listen + "\"\n");
    std::ofstream(file) << text << "[downloads]\n" << downloads;
    return loadConfig(file, {});
  };
  const auto kioskOnTheNetwork = load("0.0.0.0:8080", "");
  ASSERT_FALSE(kioskOnTheNetwork);
  EXPECT_NE(kioskOnTheNetwork.error().message.find("server.listen: 0.0.0.0 is not a loopback address"),
            std::string::npos)
      << kioskOnTheNetwork.error().message;
  EXPECT_TRUE(load("[::1]:8080", ""));
  const auto plainOnTheNetwork =
      load("127.0.0.1:8080", "listen = \"0.0.0.0:8443\"\npublic_url = \"https://booth-2.local:8443\"\n");
  ASSERT_FALSE(plainOnTheNetwork);
  EXPECT_NE(
      plainOnTheNetwork.error().message.find("downloads.listen: 0.0.0.0 without TLS: set tls_certificate and tls_key"),
      std::string::npos)
      << plainOnTheNetwork.error().message;
  EXPECT_TRUE(load("127.0.0.1:8080", "listen = \"127.0.0.1:8443\"\npublic_url = \"https://booth-2.local\"\n"))
      << "behind an HTTPS reverse proxy on the station";
  const auto halfTls = load(
      "127.0.0.1:8080", "listen = \"0.0.0.0:8443\"\npublic_url = \"https://b.local\"\ntls_certificate = \"c.pem\"\n");
  ASSERT_FALSE(halfTls);
  EXPECT_NE(halfTls.error().message.find("downloads.tls_key: missing"), std::string::npos) << halfTls.error().message;
  const auto noUrl = load("127.0.0.1:8080", "listen = \"127.0.0.1:8443\"\n");
  ASSERT_FALSE(noUrl);
  EXPECT_NE(noUrl.error().message.find("downloads.public_url: missing"), std::string::npos) << noUrl.error().message;
}

TEST(Loopback, IsTheStationItselfInEachOfItsSpellings) {
  for (const char* host : {"127.0.0.1", "127.4.5.6", "localhost", "::1", "[::1]", "::ffff:127.0.0.1"})
    EXPECT_TRUE(isLoopback(host)) << host;
  for (const char* host : {"0.0.0.0", "192.168.1.20", "::ffff:10.0.0.1", "fe80::1", "", "127"})
    EXPECT_FALSE(isLoopback(host)) << host;
}

TEST(ListenAddress, TakesHostAndPortAndRefusesTheRest) {
  const auto any = parseListenAddress("0.0.0.0:0").value();
  EXPECT_EQ(any.host, "0.0.0.0");
  EXPECT_EQ(any.port, 0);
  for (const char* bad : {"127.0.0.1", ":8080", "127.0.0.1:", "127.0.0.1:80a", "127.0.0.1:65536", "127.0.0.1:-1"})
    EXPECT_TRUE(test::failsWith(parseListenAddress(bad), ErrorCode::InvalidInput, {"listen address", bad})) << bad;
}

}  // namespace
}  // namespace scanstation::server
