// What the station keeps of a customer, and for how long, seen from outside: the raw frames are
// gone once a scan is ready (an operator's test scan asked to keep them keeps them, in its own
// folder, until it is deleted); and "delete my data" while garments are being fitted on several
// HTTP threads leaves nothing of the scan -- no file under its folder, no row, and no byte of its
// id or of its measurements in any file of the data folder (scans.db, its WAL and shared memory,
// anything else). And every file of a scan is sealed: no plain marker of it (its stature's text, a
// glb's magic, a PLY header, a PNG signature) in any file under its folder, each beginning with
// SSENC1, while the API serves the same measurements and glb; its plaintext is only ever in the
// work folder in RAM, empty once the scan is ready.

#include <fstream>
#include <set>
#include <thread>

#include "daemon_fixture.hpp"
#include "files_holding.hpp"

namespace scanstation::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kGarmentPosts = 50;
constexpr int kRounds = 3;
constexpr const char* kCustomerScan = R"({"consent": true, "consent_version": "2026-12", "field_recording": false})";

std::vector<fs::path> filesNamed(const fs::path& folder, const std::string& extension) {
  std::vector<fs::path> found;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    if (entry.path().extension() == extension) found.push_back(entry.path());
  return found;
}

// The stature as measurements.json writes it, character for character ("1726.3").
std::string statureText(const std::string& measurements) {
  const std::size_t key = measurements.find("\"stature\"");
  const std::size_t value = measurements.find("\"value\":", key);
  if (key == std::string::npos || value == std::string::npos) return "";
  std::size_t begin = measurements.find_first_not_of(' ', value + 8);
  const std::size_t end = measurements.find_first_not_of("0123456789.-", begin);
  return measurements.substr(begin, end - begin);
}

// Every file under `folder` that does not begin as a sealed file does.
std::vector<fs::path> filesNotSealed(const fs::path& folder) {
  std::vector<fs::path> found;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    if (entry.is_regular_file()) {
      std::ifstream in(entry.path(), std::ios::binary);
      std::string head(6, '\0');
      in.read(head.data(), 6);
      if (head != "SSENC1") found.push_back(entry.path());
    }
  return found;
}

std::vector<fs::path> filesUnder(const fs::path& folder) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file()) found.push_back(it->path());
  return found;
}

class DaemonPrivacy : public DaemonWithAScan {
 protected:
  // The work folder on tmpfs, of this test alone, so that what it holds can be seen.
  DaemonSettings daemonSettings() const override {
    DaemonSettings s = settings();
    s.workRoot = workRoot();
    return s;
  }
  fs::path workRoot() const { return fs::path("/dev/shm") / (temp_.path().filename().string() + "-work"); }
  void TearDown() override {
    daemon_.reset();  // stopped first: its store removes its own work folder
    std::error_code ec;
    fs::remove_all(workRoot(), ec);
  }
  // The scan's measurements as the API serves them, and its stature's text there.
  std::string statureOf(const StartedScanResponse& scan) {
    auto response = daemon_->client().Get("/api/v1/scans/" + scan.id + "/measurements", authorization(scan.token));
    EXPECT_TRUE(response && response->status == 200) << (response ? response->body : "no response");
    return response ? statureText(response->body) : "";
  }
  // A new ready customer scan (the fixture's is the first).
  StartedScanResponse readyScan() {
    auto response = daemon_->client().Post("/api/v1/scans", kCustomerScan, "application/json");
    EXPECT_TRUE(response && response->status == 202) << (response ? response->body : "no response");
    StartedScanResponse started{parse(response)["scan"]["id"], parse(response)["token"]};
    const auto end = events_->waitForScanEnd(started.id);
    EXPECT_TRUE(end && end->data["state"] == "ready") << daemon_->log();
    return started;
  }
};

TEST_F(DaemonPrivacy, TheRawFramesAreGoneOnceTheScanIsReady) {
  const fs::path folder = dataFolder() / "scans" / scan_.id;
  ASSERT_TRUE(fs::exists(folder / "body" / "measurements.json"));
  EXPECT_FALSE(fs::exists(folder / "recording"));
  EXPECT_EQ(filesNamed(dataFolder(), ".png"), std::vector<fs::path>{}) << "no frame anywhere in the data folder";
  EXPECT_EQ(filesNamed(dataFolder(), ".ply").size(), 1u) << "the body's mesh, not the capture's cloud";
  EXPECT_EQ(filesUnder(workRoot()), std::vector<fs::path>{})
      << "the work folder, in RAM, is empty once the scan is ready";
  EXPECT_FALSE(fs::exists(dataFolder() / "work")) << "no work on the data folder's disk";
  auto scan = daemon_->client().Get("/api/v1/scans/" + scan_.id, customer());
  ASSERT_TRUE(scan);
  EXPECT_EQ(parse(scan)["keep_frames"], false);
  EXPECT_EQ(parse(scan)["consent"]["version"], "2026-12");
  EXPECT_EQ(parse(scan)["consent"]["retention_seconds"], 86400)
      << "the station's retention, which the customer was shown";
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}", scan->status, scan->body));
}

TEST_F(DaemonPrivacy, EveryFileOfAReadyScanIsSealedAndTheApiServesItInPlain) {
  const fs::path folder = dataFolder() / "scans" / scan_.id;
  const std::string stature = statureOf(scan_);
  ASSERT_GT(stature.size(), 4u) << "the test needs the stature's text";
  EXPECT_EQ(filesNotSealed(folder), std::vector<fs::path>{});
  for (const std::string& marker : {stature, std::string("glTF"), std::string("ply\nformat"), std::string("\x89PNG")})
    EXPECT_EQ(filesHolding(folder, marker), std::vector<fs::path>{}) << "in plain: " << marker;
  auto glb = daemon_->client().Get("/api/v1/scans/" + scan_.id + "/body.glb", customer());
  ASSERT_TRUE(glb);
  EXPECT_EQ(glb->status, 200);
  EXPECT_TRUE(glb->body.starts_with("glTF")) << "served opened";
  // A sealed file moved to another name does not open: the API answers 500, naming no path.
  fs::rename(folder / "body.glb", folder / "body.keep");
  fs::copy_file(folder / "body" / "measurements.json", folder / "body.glb");
  auto moved = daemon_->client().Get("/api/v1/scans/" + scan_.id + "/body.glb", customer());
  ASSERT_TRUE(moved);
  EXPECT_EQ(moved->status, 500);
  EXPECT_EQ(moved->body.find(dataFolder().string()), std::string::npos) << moved->body;
}

TEST_F(DaemonPrivacy, ATestScanThatAskedKeepsItsFramesUntilItIsDeleted) {
  auto started = daemon_->client().Post("/api/v1/operator/test-scan", authorization(kOperatorToken),
                                        R"({"keep_frames": true})", "application/json");
  ASSERT_TRUE(started);
  ASSERT_EQ(started->status, 202) << started->body;
  const std::string id = parse(started)["scan"]["id"];
  ASSERT_EQ(events_->waitForScanEnd(id)->data["state"], "ready") << daemon_->log();
  const fs::path recording = dataFolder() / "scans" / id / "recording";
  EXPECT_TRUE(fs::exists(recording / "manifest.json")) << "kept in the scan's own folder";
  EXPECT_FALSE(filesNamed(recording, ".png").empty());
  EXPECT_EQ(filesNotSealed(recording), std::vector<fs::path>{}) << "the kept frames are sealed too";
  EXPECT_EQ(filesHolding(recording, "\x89PNG"), std::vector<fs::path>{});
  const json audit = parse(daemon_->client().Get("/api/v1/operator/audit", authorization(kOperatorToken)));
  bool kept = false;
  for (const json& entry : audit["entries"])
    kept |= entry["action"] == "frames-kept" && entry["scan"] == id && entry["actor"] == "operator";
  EXPECT_TRUE(kept) << audit.dump();

  auto removed = daemon_->client().Delete("/api/v1/scans/" + id, authorization(kOperatorToken));
  ASSERT_TRUE(removed);
  EXPECT_EQ(removed->status, 200) << removed->body;
  EXPECT_FALSE(fs::exists(dataFolder() / "scans" / id));
  EXPECT_EQ(filesNamed(dataFolder(), ".png"), std::vector<fs::path>{});
}

TEST_F(DaemonPrivacy, ADeleteDuringFiftyGarmentFitsLeavesNoByteOfTheScan) {
  for (int round = 0; round < kRounds; ++round) {
    const StartedScanResponse scan = round == 0 ? scan_ : readyScan();
    ASSERT_FALSE(scan.id.empty());
    const fs::path folder = dataFolder() / "scans" / scan.id;
    const std::string stature = statureOf(scan);
    ASSERT_GT(stature.size(), 4u) << "the test needs the stature's text";
    ASSERT_EQ(filesHolding(dataFolder(), stature), std::vector<fs::path>{})
        << "sealed: no file holds it even before the deletion";
    const std::string garments = "/api/v1/scans/" + scan.id + "/garments";

    // 50 fits asked for at once, each on a connection of its own; the DELETE once a few are made.
    std::vector<int> statuses(kGarmentPosts, 0);
    std::vector<std::thread> posts;
    for (int i = 0; i < kGarmentPosts; ++i)
      posts.emplace_back([&, i] {
        const std::string body = R"({"pattern": "t_shirt", "params": {"ease": )" + std::to_string(10 + i % 20) + "}}";
        auto response = daemon_->client().Post(garments, authorization(scan.token), body, "application/json");
        statuses[i] = response ? response->status : -1;
      });
    std::set<std::string> created;
    ASSERT_TRUE(events_->waitFor([&](const ReceivedEvent& e) {
      if (e.type == "garment" && e.data["scan"] == scan.id && e.data["change"] == "created")
        created.insert(e.data["id"]);
      return created.size() >= 2;
    })) << daemon_->log();
    auto removed = daemon_->client().Delete("/api/v1/scans/" + scan.id, authorization(scan.token));
    for (std::thread& post : posts) post.join();
    ASSERT_TRUE(removed);
    EXPECT_EQ(removed->status, 200) << removed->body;
    EXPECT_TRUE(conformsToApi("DELETE", "/api/v1/scans/{id}", removed->status, removed->body));
    int made = 0;
    for (int status : statuses) {
      // Made before the deletion, or refused: the scan was gone (404), or its token with it (401).
      EXPECT_TRUE(status == 201 || status == 404 || status == 401) << "round " << round << ": " << status;
      made += status == 201;
    }
    EXPECT_GE(made, 2) << "round " << round;
    EXPECT_LT(made, kGarmentPosts) << "round " << round << ": the deletion came after every fit; the race was not run";

    // Every request has been answered: whatever a fit left would be there by now.
    EXPECT_FALSE(fs::exists(folder)) << "round " << round;
    EXPECT_EQ(rowsOfScan(scan.id), 0u) << "round " << round;
    EXPECT_TRUE(halfWritten().empty()) << "round " << round;
    EXPECT_EQ(filesUnder(workRoot()), std::vector<fs::path>{}) << "round " << round;
    EXPECT_EQ(filesHolding(dataFolder(), scan.id), std::vector<fs::path>{}) << "round " << round << ": the scan's id";
    EXPECT_EQ(filesHolding(dataFolder(), stature), std::vector<fs::path>{})
        << "round " << round << ": its stature, " << stature;
  }
  EXPECT_EQ(daemon_->stop(SIGTERM), 0) << daemon_->log();
}

}  // namespace
}  // namespace scanstation::test
