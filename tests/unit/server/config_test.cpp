// The daemon's config: relative paths taken from the file's folder (the rig's recording too,
// inside its sim: address), defaults for what the file leaves out, the listen address's forms,
// and the download links' host, which phones must be able to reach.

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
operator_token = "sixteen-characters"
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
  text.insert(text.find("definition ="), "field_recordings = \"../field\"\n");
  const auto config = parseConfig(text, "/etc/scanstation/scanstation.toml");
  ASSERT_TRUE(config) << config.error().message;
  EXPECT_EQ(config->rigBackend, "hardware:/etc/scanstation/stations/booth.toml");
  EXPECT_EQ(config->fieldRecordings, std::filesystem::path("/etc/field"));
  EXPECT_FALSE(parseConfig(kMinimal, "/etc/scanstation/scanstation.toml")->fieldRecordings) << "off unless set";
  for (const char* backend : {"hardware", "hardware:", "sim:", "usb:/dev/x"}) {
    std::string bad = kMinimal;
    bad.replace(bad.find("sim:../recordings/demo?pace=real&timeout=back-mid:0"), 51, backend);
    const auto refused = parseConfig(bad, "/etc/scanstation/scanstation.toml");
    ASSERT_FALSE(refused) << backend;
    EXPECT_NE(refused.error().message.find("rig.backend: '" + std::string(backend) + "': expected sim:RECORDING_FOLDER"),
              std::string::npos)
        << refused.error().message;
  }
}

TEST(DaemonConfig, DownloadLinksAreOffAndTheApiTheStationsOwnUnlessConfigured) {
  const auto plain = parseConfig(kMinimal, "/etc/scanstation/scanstation.toml").value();
  EXPECT_TRUE(plain.shareHost.empty());
  EXPECT_EQ(plain.shareLinkLifetime, std::chrono::minutes(15));
  EXPECT_FALSE(plain.apiFromNetwork);
  const auto shared = parseConfig(std::string(kMinimal) + "[downloads]\nshare_host = \"booth-2.local\"\nlink_seconds = 60\n",
                                  "/etc/scanstation/scanstation.toml")
                          .value();
  EXPECT_EQ(shared.shareHost, "booth-2.local");
  EXPECT_EQ(shared.shareLinkLifetime, std::chrono::seconds(60));
  const auto ipv6 = parseConfig(std::string(kMinimal) + "[downloads]\nshare_host = \"fd00::20\"\n", "/etc/scanstation/scanstation.toml");
  ASSERT_TRUE(ipv6) << ipv6.error().message;
  EXPECT_EQ(ipv6->shareHost, "fd00::20");
}

TEST(DaemonConfig, ADownloadHostIsAHostAloneAndBadValuesAreRefusedByName) {
  for (const auto& [line, expected] : std::vector<std::pair<std::string, std::string>>{
           {"share_host = \"http://192.168.1.20\"", "downloads.share_host: 'http://192.168.1.20': expected a host name or an IP address"},
           {"share_host = \"booth 2\"", "downloads.share_host: 'booth 2': expected a host name"},
           {"share_host = \"booth-2.local:8080\"", "downloads.share_host: 'booth-2.local:8080': expected a host name"},
           {"share_host = \"192.168.1.20:8080\"", "downloads.share_host: '192.168.1.20:8080': expected a host name"},
           {"share_host = \"\"", "downloads.share_host: expected a non-empty string"},
           {"share_host = 7", "downloads.share_host: expected a non-empty string"},
           {"link_seconds = 0", "downloads.link_seconds: 0 is out of range [1, 86400]"},
           {"shared = true", "downloads.shared: unknown key (downloads has link_seconds, share_host)"}}) {
    const auto config = parseConfig(std::string(kMinimal) + "[downloads]\n" + line + "\n", "/etc/scanstation.toml");
    ASSERT_FALSE(config) << line;
    EXPECT_NE(config.error().message.find(expected), std::string::npos) << config.error().message;
    EXPECT_NE(config.error().message.find("/etc/scanstation.toml:"), std::string::npos) << "where: " << config.error().message;
  }
  const auto notABool = parseConfig(std::string(kMinimal).replace(1, 9, "[server]\napi_from_network = \"yes\"\n"), "/etc/s.toml");
  ASSERT_FALSE(notABool);
  EXPECT_NE(notABool.error().message.find("server.api_from_network: expected true or false"), std::string::npos)
      << notABool.error().message;
}

// A link to the station's address on the network opens nothing on a phone while the daemon
// listens on loopback alone: refused when the daemon starts.
TEST(DaemonConfig, ADownloadHostTheDaemonDoesNotListenOnIsRefused) {
  test::TempFolder folder;
  const auto load = [&](const std::string& listen, const std::string& host) {
    const auto file = folder.path() / "scanstation.toml";
    std::string text = kMinimal;
    text.replace(1, 9, "[server]\nlisten = \"" + listen + "\"\n");
    std::ofstream(file) << text << "[downloads]\nshare_host = \"" << host << "\"\n";
    return loadConfig(file, {});
  };
  const auto unreachable = load("127.0.0.1:8080", "192.168.1.20");
  ASSERT_FALSE(unreachable);
  EXPECT_NE(unreachable.error().message.find("downloads.share_host: phones are to reach the station at 192.168.1.20, but it listens on 127.0.0.1"),
            std::string::npos)
      << unreachable.error().message;
  EXPECT_TRUE(load("0.0.0.0:8080", "192.168.1.20"));
  // On the share address alone, the kiosk's loopback would find no API to answer it.
  const auto kioskLocked = load("192.168.1.20:8080", "192.168.1.20");
  ASSERT_FALSE(kioskLocked);
  EXPECT_NE(kioskLocked.error().message.find("server.listen: on 192.168.1.20 alone, the station's own screen"), std::string::npos)
      << kioskLocked.error().message;
  EXPECT_TRUE(load("127.0.0.1:8080", "127.0.0.1")) << "on the station itself (the tests)";
}

TEST(Loopback, IsTheStationItselfInEachOfItsSpellings) {
  for (const char* host : {"127.0.0.1", "127.4.5.6", "localhost", "::1", "[::1]", "::ffff:127.0.0.1"}) EXPECT_TRUE(isLoopback(host)) << host;
  for (const char* host : {"0.0.0.0", "192.168.1.20", "::ffff:10.0.0.1", "fe80::1", "", "127"}) EXPECT_FALSE(isLoopback(host)) << host;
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
