// The daemon's life: refused configs, a clean stop on SIGTERM, a crash (SIGKILL) in the middle
// of processing and the restart after it, and customer data expiring on its own.

#include "daemon_fixture.hpp"

namespace scanstation::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST_F(DaemonTest, ACrashDuringProcessingLosesOnlyThatScan) {
  std::string kept, keptGlb, keptMeasurements, interrupted;
  {
    auto daemon = start(settings());
    ASSERT_TRUE(daemon->running()) << daemon->log();
    EventStream events(daemon->port());
    ASSERT_TRUE(events.open());
    const StartedScanResponse first = postScan(*daemon);
    ASSERT_EQ(events.waitForScanEnd(first.id)->data["state"], "ready");
    kept = first.id;
    keptGlb = daemon->client().Get("/api/v1/scans/" + kept + "/body.glb", authorization(first.token))->body;
    keptMeasurements =
        daemon->client().Get("/api/v1/scans/" + kept + "/measurements", authorization(first.token))->body;

    const StartedScanResponse second = postScan(*daemon);
    interrupted = second.id;
    ASSERT_TRUE(events.waitFor([&](const ReceivedEvent& e) {
      return e.type == "scan" && e.data["id"] == interrupted && e.data["state"] == "processing";
    }));
    EXPECT_EQ(daemon->stop(SIGKILL), 128 + SIGKILL);
  }
  auto daemon = start(settings());
  ASSERT_TRUE(daemon->running()) << daemon->log();
  httplib::Client c = daemon->client();
  auto scan = c.Get("/api/v1/scans/" + interrupted, authorization(kOperatorToken));
  ASSERT_TRUE(scan);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}", scan->status, scan->body));
  EXPECT_EQ(json::parse(scan->body)["state"], "failed");
  EXPECT_NE(json::parse(scan->body)["failure"].get<std::string>().find("interrupted by a restart"), std::string::npos);
  EXPECT_FALSE(fs::exists(dataFolder() / "scans" / interrupted));
  EXPECT_TRUE(halfWritten().empty());
  // The other scan is intact, byte for byte.
  auto glb = c.Get("/api/v1/scans/" + kept + "/body.glb", authorization(kOperatorToken));
  ASSERT_TRUE(glb);
  EXPECT_EQ(glb->status, 200);
  EXPECT_TRUE(glb->body == keptGlb);
  auto measurements = c.Get("/api/v1/scans/" + kept + "/measurements", authorization(kOperatorToken));
  ASSERT_TRUE(measurements);
  EXPECT_EQ(measurements->body, keptMeasurements);
  EXPECT_EQ(daemon->stop(SIGTERM), 0) << daemon->log();
}

TEST_F(DaemonTest, LeftoversOfACrashAreRemovedAtStart) {
  fs::create_directories(dataFolder() / "scans" / ".0123.partial-1-2" / "recording");
  fs::create_directories(dataFolder() / "scans" / "ffffffffffffffffffffffffffffffff" / "body");
  std::ofstream(dataFolder() / "scans" / ".deleting-abc") << "half removed";
  auto daemon = start(settings());
  ASSERT_TRUE(daemon->running()) << daemon->log();
  EXPECT_TRUE(fs::is_empty(dataFolder() / "scans")) << "staging folders, folders being removed, folders of no scan";
}

TEST_F(DaemonTest, SigtermDuringACaptureStopsCleanlyAndTheScanFails) {
  std::string id;
  {
    auto daemon = start(settings("?pace=real"));
    ASSERT_TRUE(daemon->running()) << daemon->log();
    EventStream events(daemon->port());
    ASSERT_TRUE(events.open());
    id = postScan(*daemon).id;
    ASSERT_TRUE(events.waitFor([&](const ReceivedEvent& e) { return e.data.value("state", "") == "capturing"; }));
    EXPECT_EQ(daemon->stop(SIGTERM), 0) << daemon->log();
  }
  auto daemon = start(settings());
  ASSERT_TRUE(daemon->running()) << daemon->log();
  auto scan = daemon->client().Get("/api/v1/scans/" + id, authorization(kOperatorToken));
  ASSERT_TRUE(scan);
  EXPECT_EQ(json::parse(scan->body)["state"], "failed");
  EXPECT_NE(json::parse(scan->body)["failure"].get<std::string>().find("shut down"), std::string::npos) << scan->body;
  EXPECT_TRUE(halfWritten().empty());
}

TEST_F(DaemonTest, CustomerScansExpireAfterTheRetentionPeriod) {
  DaemonSettings s = settings();
  s.retentionSeconds = 1;
  auto daemon = start(s);
  ASSERT_TRUE(daemon->running()) << daemon->log();
  EventStream events(daemon->port());
  ASSERT_TRUE(events.open());
  const StartedScanResponse scan = postScan(*daemon);
  const auto deleted = events.waitFor(
      [&](const ReceivedEvent& e) { return e.data.value("id", "") == scan.id && e.data["state"] == "deleted"; });
  ASSERT_TRUE(deleted.has_value());
  EXPECT_EQ(deleted->data["by"], "retention");
  // Only once it was done: it was ready before it went.
  EXPECT_TRUE(events.waitFor(
      [&](const ReceivedEvent& e) { return e.data.value("id", "") == scan.id && e.data["state"] == "ready"; }));
  EXPECT_FALSE(fs::exists(dataFolder() / "scans" / scan.id));
  EXPECT_EQ(rowsOfScan(scan.id), 0u);
}

struct ConfigCase {
  const char* name;
  std::string replace, with;           // in the valid config's text
  std::vector<std::string> arguments;  // added to the command line
  std::string message;                 // the one line must hold this
  std::string token = kOperatorToken;  // in the operator's token file
};
using test::PrintTo;

class DaemonConfig : public DaemonTest, public ::testing::WithParamInterface<ConfigCase> {};

TEST_P(DaemonConfig, IsRefusedAtStartNamingTheKey) {
  const ConfigCase& c = GetParam();
  std::string text = daemonConfig(settings());
  if (!c.replace.empty()) {
    const std::size_t at = text.find(c.replace);
    ASSERT_NE(at, std::string::npos) << c.replace;
    text.replace(at, c.replace.size(), c.with);
  }
  const fs::path config = temp_.path() / "config.toml";
  std::ofstream(config) << text;
  writeDaemonSecrets(settings(), c.token);
  std::vector<std::string> arguments = {"--config", config.string()};
  arguments.insert(arguments.end(), c.arguments.begin(), c.arguments.end());
  const ExitResult result = runDaemonToExit(arguments);
  EXPECT_EQ(result.status, 1);
  EXPECT_TRUE(result.stderrText.starts_with("scanstationd: ")) << result.stderrText;
  EXPECT_NE(result.stderrText.find(c.message), std::string::npos) << result.stderrText;
}

INSTANTIATE_TEST_SUITE_P(
    Bad, DaemonConfig,
    ::testing::Values(
        ConfigCase{"UnknownKey", "[store]\n", "[store]\ncolour = \"blue\"\n", {}, "store.colour: unknown key"},
        ConfigCase{"UnknownSection", "[log]\n", "[logs]\n", {}, "logs: unknown section"},
        ConfigCase{"PortOutOfRange", "127.0.0.1:0", "127.0.0.1:70000", {}, "server.listen"},
        ConfigCase{"RetentionNotANumber",
                   "retention_seconds = 86400",
                   "retention_seconds = \"a day\"",
                   {},
                   "store.retention_seconds: expected an integer"},
        ConfigCase{"ShortToken",
                   "",
                   "",
                   {},
                   "access.operator_token_file: credential 'operator-token': the operator token is 5 characters long; "
                   "it needs at least 32",
                   "short"},
        ConfigCase{"ShippedToken",
                   "",
                   "",
                   {},
                   "words of the example shipped in the docs",
                   "example-operator-token-replace-me-000000"},
        ConfigCase{"TokenInTheConfig",
                   "operator_token_file = ",
                   "operator_token = \"a\"\n# ",
                   {},
                   "access.operator_token: removed: the token is a secret"},
        ConfigCase{
            "KioskOnTheNetwork", "127.0.0.1:0", "0.0.0.0:0", {}, "server.listen: 0.0.0.0 is not a loopback address"},
        ConfigCase{"MissingBackend", "backend = ", "# backend = ", {}, "rig.backend: missing"},
        ConfigCase{"NotToml", "[server]", "[server", {}, "config.toml:1"},
        ConfigCase{"HardwareWithoutWiring", "", "", {"--rig", "hardware"}, "hardware:STATION_WIRING"},
        ConfigCase{
            "HardwareNoWiring", "", "", {"--rig", "hardware:/nonexistent/station.toml"}, "/nonexistent/station.toml"},
        ConfigCase{"NoRecording", "", "", {"--rig", "sim:/nonexistent/recording"}, "/nonexistent/recording"},
        ConfigCase{"BadListenOverride", "", "", {"--listen", "localhost"}, "--listen"}),
    test::CaseName());

}  // namespace
}  // namespace scanstation::test
