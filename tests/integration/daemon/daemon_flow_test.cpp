// scanstationd driven over HTTP as the kiosk and an operator drive it: the whole flow of a
// scan, each rig fault, and the API's contract (docs/api/openapi.json) on every response.

#include <tiny_gltf.h>

#include <set>

#include "daemon_fixture.hpp"
#include "scanstation/server/store.hpp"

namespace scanstation::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST_F(DaemonTest, ScanFromConsentToDeletion) {
  auto daemon = start(settings());
  ASSERT_TRUE(daemon->running()) << daemon->log();
  EventStream events(daemon->port());
  ASSERT_TRUE(events.open());
  const StartedScanResponse scan = postScan(*daemon);
  ASSERT_FALSE(scan.token.empty());

  const auto end = events.waitForScanEnd(scan.id);
  ASSERT_TRUE(end.has_value());
  ASSERT_EQ(end->data["state"], "ready") << end->data.dump() << "\n" << daemon->log();

  // Every state change in order, and the capture's progress rising to the whole.
  std::vector<std::string> steps;
  double captureProgress = 0;
  for (const ReceivedEvent& e : events.received()) {
    if (e.data.value("id", "") != scan.id) continue;
    if (e.type == "scan")
      steps.push_back(e.data["state"].get<std::string>() + "/" + e.data["stage"].get<std::string>());
    if (e.type == "progress" && e.data["stage"] == "capture") {
      EXPECT_GT(e.data["progress"].get<double>(), captureProgress);
      captureProgress = e.data["progress"];
    }
  }
  EXPECT_EQ(steps, (std::vector<std::string>{"consent_given/", "capturing/capture", "processing/process",
                                             "processing/body", "processing/export", "ready/export"}));
  EXPECT_DOUBLE_EQ(captureProgress, 1.0);

  httplib::Client client = daemon->client();
  const auto customer = authorization(scan.token);
  auto got = client.Get("/api/v1/scans/" + scan.id, customer);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->status, 200);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}", 200, got->body));
  EXPECT_EQ(parse(got)["state"], "ready");

  auto status = client.Get("/api/v1/status");
  ASSERT_TRUE(status);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/status", status->status, status->body));
  EXPECT_EQ(parse(status)["station"]["state"], "idle");
  EXPECT_EQ(parse(status)["rig"]["heads_connected"], 12);
  // The schedule holds every head once, so a capture's progress says which have captured.
  std::set<std::string> scheduled;
  const nlohmann::json station = parse(status);
  for (const auto& group : station["rig"]["groups"])
    for (const auto& head : group) EXPECT_TRUE(scheduled.insert(head.get<std::string>()).second) << head;
  EXPECT_EQ(scheduled.size(), 12u);
  EXPECT_EQ(station["store"]["retention_seconds"], 86400);

  auto measurements = client.Get("/api/v1/scans/" + scan.id + "/measurements", customer);
  ASSERT_TRUE(measurements);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}/measurements", measurements->status, measurements->body));
  const double waist = parse(measurements)["girths"]["waist"]["value"];
  EXPECT_GT(waist, 600);
  EXPECT_LT(waist, 1000) << "the shipped average male's waist, in millimetres";

  auto glb = client.Get("/api/v1/scans/" + scan.id + "/body.glb", customer);
  ASSERT_TRUE(glb);
  ASSERT_EQ(glb->status, 200);
  EXPECT_EQ(glb->get_header_value("Content-Type"), "model/gltf-binary");
  tinygltf::TinyGLTF reader;
  tinygltf::Model model;
  std::string error, warning;
  ASSERT_TRUE(reader.LoadBinaryFromMemory(
      &model, &error, &warning, reinterpret_cast<const unsigned char*>(glb->body.data()), unsigned(glb->body.size())))
      << error;
  EXPECT_EQ(model.materials.size(), 7u) << "one material per body part";
  const auto& position = model.accessors[model.meshes.at(0).primitives.at(0).attributes.at("POSITION")];
  ASSERT_EQ(position.maxValues.size(), 3u);
  EXPECT_GT(position.maxValues[1], 1.5) << "stature in metres";
  EXPECT_LT(position.maxValues[1], 1.9);

  auto removed = client.Delete("/api/v1/scans/" + scan.id, customer);
  ASSERT_TRUE(removed);
  EXPECT_EQ(removed->status, 200) << removed->body;
  EXPECT_TRUE(conformsToApi("DELETE", "/api/v1/scans/{id}", removed->status, removed->body));
  EXPECT_TRUE(events.waitFor([&](const ReceivedEvent& e) { return e.data.value("state", "") == "deleted"; }));

  // Nothing of the scan is left: no file, no row; its token opens nothing any more.
  EXPECT_FALSE(fs::exists(dataFolder() / "scans" / scan.id));
  EXPECT_EQ(rowsOfScan(scan.id), 0u);
  EXPECT_TRUE(halfWritten().empty());
  auto gone = client.Get("/api/v1/scans/" + scan.id, customer);
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->status, 401);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}", 401, gone->body));
  auto operatorView = client.Get("/api/v1/scans/" + scan.id, authorization(kOperatorToken));
  ASSERT_TRUE(operatorView);
  EXPECT_EQ(operatorView->status, 404);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}", 404, operatorView->body));

  // The deletion is audited (the audit keeps a digest of the id of what was deleted, nothing of it).
  auto audit = client.Get("/api/v1/operator/audit", authorization(kOperatorToken));
  ASSERT_TRUE(audit);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/operator/audit", audit->status, audit->body));
  std::vector<std::string> actions;
  const json log = parse(audit);
  for (const auto& entry : log["entries"])
    if (entry["scan"] == server::deletedScanReference(scan.id))
      actions.push_back(entry["actor"].get<std::string>() + " " + entry["action"].get<std::string>());
  EXPECT_EQ(actions, (std::vector<std::string>{"customer scan-created", "customer scan-deleted"}));
  EXPECT_EQ(log.dump().find(scan.id), std::string::npos) << "nothing in the audit names the deleted scan";
  EXPECT_EQ(daemon->stop(SIGTERM), 0) << daemon->log();
}

TEST_F(DaemonTest, OneScanAtATime) {
  auto daemon = start(settings("?pace=real"));  // a capture at the rig's pace: long enough to be busy
  ASSERT_TRUE(daemon->running()) << daemon->log();
  EventStream events(daemon->port());
  ASSERT_TRUE(events.open());
  const StartedScanResponse first = postScan(*daemon);
  auto second =
      daemon->client().Post("/api/v1/scans", R"({"consent": true, "consent_version": "2026-12"})", "application/json");
  ASSERT_TRUE(second);
  EXPECT_EQ(second->status, 409);
  EXPECT_TRUE(conformsToApi("POST", "/api/v1/scans", 409, second->body));
  auto status = daemon->client().Get("/api/v1/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(parse(status)["current_scan"]["id"], first.id);
  EXPECT_EQ(parse(status)["station"]["state"], "busy");
  // Not while it is being worked on, and not a file of it before it is ready.
  auto early = daemon->client().Get("/api/v1/scans/" + first.id + "/body.glb", authorization(first.token));
  ASSERT_TRUE(early);
  EXPECT_EQ(early->status, 409);
  auto removed = daemon->client().Delete("/api/v1/scans/" + first.id, authorization(first.token));
  ASSERT_TRUE(removed);
  EXPECT_EQ(removed->status, 409);
  EXPECT_TRUE(conformsToApi("DELETE", "/api/v1/scans/{id}", 409, removed->body));
  ASSERT_TRUE(events.waitForScanEnd(first.id));
  EXPECT_EQ(postScan(*daemon).token.empty(), false) << "idle again: the next scan is taken";
}

struct FaultCase {
  const char* name;
  const char* query;  // appended to sim:RECORDING
  std::vector<std::string> reason;
  const char* rigEvent;  // the kind of the "rig" event published
};
using test::PrintTo;

class DaemonFault : public DaemonTest, public ::testing::WithParamInterface<FaultCase> {};

TEST_P(DaemonFault, EndsInAFailedScanWithItsReasonAndTheDaemonServesOn) {
  const FaultCase& fault = GetParam();
  auto daemon = start(settings(fault.query));
  ASSERT_TRUE(daemon->running()) << daemon->log();
  EventStream events(daemon->port());
  ASSERT_TRUE(events.open());
  const StartedScanResponse scan = postScan(*daemon);
  const auto end = events.waitForScanEnd(scan.id);
  ASSERT_TRUE(end.has_value());
  EXPECT_EQ(end->data["state"], "failed") << end->data.dump();
  const std::string failure = end->data.value("failure", "");
  EXPECT_TRUE(failure.starts_with("capture: ")) << failure;
  for (const std::string& part : fault.reason) EXPECT_NE(failure.find(part), std::string::npos) << failure;
  EXPECT_TRUE(
      events.waitFor([&](const ReceivedEvent& e) { return e.type == "rig" && e.data["kind"] == fault.rigEvent; }));

  auto got = daemon->client().Get("/api/v1/scans/" + scan.id, authorization(scan.token));
  ASSERT_TRUE(got);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}", got->status, got->body));
  EXPECT_EQ(parse(got)["failure"], failure);
  auto measurements = daemon->client().Get("/api/v1/scans/" + scan.id + "/measurements", authorization(scan.token));
  ASSERT_TRUE(measurements);
  EXPECT_EQ(measurements->status, 409);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}/measurements", 409, measurements->body));
  EXPECT_FALSE(fs::exists(dataFolder() / "scans" / scan.id)) << "a failed scan keeps no files";

  auto status = daemon->client().Get("/api/v1/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(status->status, 200);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/status", 200, status->body));
  EXPECT_EQ(parse(status)["station"]["state"], "idle");
  EXPECT_EQ(daemon->stop(SIGTERM), 0) << daemon->log();
}

INSTANTIATE_TEST_SUITE_P(
    Rig, DaemonFault,
    ::testing::Values(
        FaultCase{"HeadDisconnects", "?disconnect=front-low:5", {"front-low", "disconnected"}, "head-disconnected"},
        FaultCase{"HeadTimesOut", "?timeout=back-mid:0", {"back-mid", "no frame within"}, "head-timeout"},
        FaultCase{"FrameCorrupt", "?corrupt=left-high:3", {"left-high", "corrupt"}, "frame-corrupt"},
        FaultCase{"InterlockOpens", "?interlock_ms=300", {"interlock opened"}, "interlock-opened"}),
    test::CaseName());

}  // namespace
}  // namespace scanstation::test
