// The daemon's config: relative paths taken from the file's folder (the rig's recording too,
// inside its sim: address), defaults for what the file leaves out, the listen address's forms.

#include <gtest/gtest.h>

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

TEST(ListenAddress, TakesHostAndPortAndRefusesTheRest) {
  const auto any = parseListenAddress("0.0.0.0:0").value();
  EXPECT_EQ(any.host, "0.0.0.0");
  EXPECT_EQ(any.port, 0);
  for (const char* bad : {"127.0.0.1", ":8080", "127.0.0.1:", "127.0.0.1:80a", "127.0.0.1:65536", "127.0.0.1:-1"})
    EXPECT_TRUE(test::failsWith(parseListenAddress(bad), ErrorCode::InvalidInput, {"listen address", bad})) << bad;
}

}  // namespace
}  // namespace scanstation::server
