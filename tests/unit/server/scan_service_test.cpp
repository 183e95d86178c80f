// The scan service's privacy rules: which scans keep their raw frames, when a customer scan
// expires, that the retention sweep deletes every expired scan it can and goes on past one it
// cannot, that a deletion whose audit entry cannot be written still succeeds (the data is gone),
// and that a scan is started with what its customer agreed to.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "scanstation/common/clock.hpp"
#include "scanstation/pipeline/rig_address.hpp"
#include "scanstation/server/garment_service.hpp"
#include "scanstation/server/scan_service.hpp"
#include "test_recording.hpp"
#include "test_store.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr std::int64_t kDayMs = 24 * 3600 * 1000;

ScanRequest customer(bool fieldRecording) {
  ScanRequest request;
  request.consent = {"2026-12", 86400, unixMillisecondsNow(), fieldRecording};
  return request;
}

ScanRequest testScan(bool keepFrames) {
  ScanRequest request;
  request.kind = ScanKind::Test;
  request.keepFrames = keepFrames;
  return request;
}

TEST(KeepsFrames, OnlyForATestScanThatAsksOrAFieldRecordingConsentOnAStationThatKeepsThem) {
  EXPECT_TRUE(keepsFrames(testScan(true), false));
  EXPECT_FALSE(keepsFrames(testScan(false), true));
  EXPECT_TRUE(keepsFrames(customer(true), true));
  EXPECT_FALSE(keepsFrames(customer(true), false)) << "the station keeps no field recordings";
  EXPECT_FALSE(keepsFrames(customer(false), true)) << "the customer did not agree";
  ScanRequest asking = customer(false);
  asking.keepFrames = true;
  EXPECT_FALSE(keepsFrames(asking, true)) << "a customer's request cannot ask for it";
}

TEST(IsExpired, AtTheShorterOfTheStationsRetentionAndTheOneTheCustomerWasShown) {
  const std::int64_t now = 100 * kDayMs;
  ScanRecord scan;
  scan.createdAtMs = now - 2 * kDayMs;
  scan.consent.retentionSeconds = 0;  // not recorded: the station's
  EXPECT_TRUE(isExpired(scan, 24h, now));
  EXPECT_FALSE(isExpired(scan, 72h, now));
  scan.consent.retentionSeconds = 24 * 3600;  // promised a day, the station now keeps three
  EXPECT_TRUE(isExpired(scan, 72h, now));
  scan.consent.retentionSeconds = 7 * 24 * 3600;  // shown a week, the station now keeps one day
  EXPECT_TRUE(isExpired(scan, 24h, now));
  scan.kind = ScanKind::Test;
  EXPECT_FALSE(isExpired(scan, 24h, now)) << "an operator's test scan is no customer's data";
}

// A scan service on the simulated rig replaying the test rig's small recording, over a store
// of its own.
class ScanServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(test::writeTestRecording(temp_.path() / "recording", test::testRig()));
    auto store = Store::open(temp_.path() / "data", test::storeOptions());
    ASSERT_TRUE(store) << store.error().message;
    store_ = std::move(*store);
    garments_ = std::make_unique<GarmentService>(*store_, events_);
    service_ = makeService();
  }
  std::unique_ptr<ScanService> makeService() {
    auto rig = createRig("sim:" + (temp_.path() / "recording").string(), std::make_shared<SteadyClock>());
    EXPECT_TRUE(rig) << rig.error().message;
    ScanServiceOptions options;
    options.retention = 24h;
    auto service = ScanService::create(*store_, events_, *garments_, std::move(*rig), options);
    EXPECT_TRUE(service) << service.error().message;
    return service ? std::move(*service) : nullptr;
  }
  // A ready customer scan made `ageDays` ago, with a file in its folder.
  void addScan(const std::string& id, int ageDays) {
    ScanRecord scan;
    scan.id = id;
    scan.state = ScanState::Ready;
    scan.createdAtMs = scan.updatedAtMs = unixMillisecondsNow() - ageDays * kDayMs;
    scan.consent = {"2026-12", 86400, scan.createdAtMs, false};
    ASSERT_TRUE(store_->insertScan(scan, std::nullopt));
    auto work = store_->workFolder();
    ASSERT_TRUE(work);
    ASSERT_TRUE(writeFileAtomically(work->path() / "body.glb", std::string_view("glb")));
    ASSERT_TRUE(store_->moveIntoScan(id, work->path() / "body.glb", "body.glb"));
  }
  void sql(const std::string& statement) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((temp_.path() / "data" / "scans.db").c_str(), &db), SQLITE_OK);
    char* message = nullptr;
    EXPECT_EQ(sqlite3_exec(db, statement.c_str(), nullptr, nullptr, &message), SQLITE_OK) << (message ? message : "");
    sqlite3_free(message);
    sqlite3_close(db);
  }
  bool exists(const std::string& id) { return store_->findScan(id)->has_value(); }

  test::TempFolder temp_;
  std::unique_ptr<Store> store_;
  EventBus events_;
  std::unique_ptr<GarmentService> garments_;
  std::unique_ptr<ScanService> service_;
};

TEST_F(ScanServiceTest, TheSweepDeletesEveryExpiredScanItCanAndCountsTheOneItCannot) {
  const std::string first = std::string(31, '0') + "1", held = std::string(31, '0') + "2",
                    last = std::string(31, '0') + "3", fresh = std::string(31, '0') + "4";
  addScan(first, 3);
  addScan(held, 2);
  addScan(last, 1);
  addScan(fresh, 0);
  // The held scan's row cannot be deleted (as if its page could not be written).
  sql("CREATE TRIGGER held BEFORE DELETE ON scans WHEN old.id = '" + held +
      "' BEGIN SELECT RAISE(ABORT, 'held for the test'); END");
  auto swept = service_->removeExpired();
  ASSERT_TRUE(swept) << swept.error().message;
  EXPECT_EQ(swept->removed, 2u);
  EXPECT_EQ(swept->failed, 1u);
  EXPECT_FALSE(exists(first));
  EXPECT_FALSE(exists(last)) << "the sweep went on past the scan it could not delete";
  EXPECT_TRUE(exists(held));
  EXPECT_TRUE(exists(fresh)) << "not expired";
  EXPECT_FALSE(fs::exists(store_->scanFolder(last)));
  // The next sweep tries again, and finishes it once it can.
  sql("DROP TRIGGER held");
  swept = service_->removeExpired();
  ASSERT_TRUE(swept);
  EXPECT_EQ(swept->removed, 1u);
  EXPECT_EQ(swept->failed, 0u);
  EXPECT_FALSE(exists(held));
  std::size_t expiredEntries = 0;
  const auto log = store_->auditLog();
  ASSERT_TRUE(log);
  for (const AuditEntry& entry : *log) expiredEntries += entry.action == "scan-expired" && entry.actor == "retention";
  EXPECT_EQ(expiredEntries, 3u);
}

TEST_F(ScanServiceTest, ADeletionWhoseAuditEntryCannotBeWrittenStillSucceeds) {
  const std::string id = std::string(31, '0') + "5";
  addScan(id, 0);
  sql("CREATE TRIGGER full BEFORE INSERT ON audit WHEN new.action = 'scan-deleted' BEGIN SELECT RAISE(ABORT, 'audit "
      "full'); END");
  EXPECT_TRUE(service_->remove(id, "customer"));
  EXPECT_FALSE(exists(id));
  EXPECT_FALSE(fs::exists(store_->scanFolder(id)));
  EXPECT_TRUE(test::failsWith(service_->remove(id, "customer"), ErrorCode::NotFound, {id}));
}

TEST_F(ScanServiceTest, ACustomerScanStartsWithWhatTheCustomerAgreedTo) {
  ScanRequest request = customer(true);
  request.consent.atMs = 1767225600000;
  auto started = service_->start(request, "customer");
  ASSERT_TRUE(started) << started.error().message;
  EXPECT_FALSE(started->token.empty());
  auto stored = store_->findScan(started->scan.id);
  ASSERT_TRUE(stored && *stored);
  EXPECT_EQ((*stored)->consent.version, "2026-12");
  EXPECT_EQ((*stored)->consent.retentionSeconds, 86400);
  EXPECT_EQ((*stored)->consent.atMs, 1767225600000);
  EXPECT_TRUE((*stored)->consent.fieldRecording);
  EXPECT_FALSE((*stored)->keepFrames) << "this station keeps no field recordings";
  EXPECT_EQ(scanToJson(started->scan)["consent"]["version"], "2026-12");
}

TEST_F(ScanServiceTest, AnOperatorsTestScanRecordsTheOperatorsConsentAndKeepsFramesWhenAsked) {
  auto started = service_->start(testScan(true), "operator");
  ASSERT_TRUE(started) << started.error().message;
  EXPECT_TRUE(started->token.empty());
  auto stored = store_->findScan(started->scan.id);
  ASSERT_TRUE(stored && *stored);
  EXPECT_EQ((*stored)->consent.version, kOperatorTestConsent);
  EXPECT_GT((*stored)->consent.atMs, 0);
  EXPECT_TRUE((*stored)->keepFrames);
}

TEST_F(ScanServiceTest, ACustomerScanWithoutItsConsentOrAskingToKeepFramesIsRefused) {
  ScanRequest unversioned = customer(false);
  unversioned.consent.version.clear();
  EXPECT_TRUE(test::failsWith(service_->start(unversioned, "customer"), ErrorCode::InvalidInput, {"consent_version"}));
  ScanRequest untimed = customer(false);
  untimed.consent.atMs = 0;
  EXPECT_TRUE(test::failsWith(service_->start(untimed, "customer"), ErrorCode::InvalidInput, {"when"}));
  ScanRequest keeping = customer(false);
  keeping.keepFrames = true;
  EXPECT_TRUE(test::failsWith(service_->start(keeping, "customer"), ErrorCode::InvalidInput,
                              {"keep_frames", "field-recording consent"}));
  EXPECT_TRUE(store_->listScans()->empty()) << "a refused scan leaves no row";
}

}  // namespace
}  // namespace scanstation::server
