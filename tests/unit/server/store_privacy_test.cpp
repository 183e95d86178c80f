// The store keeps the least and deletes completely: its data folder and everything in it
// private (0700 folders, 0600 files, tightened at open when looser); a deleted scan leaves no
// readable byte in any file of the data folder (SQLite's secure_delete, the WAL truncated, the
// audit log keeping only a digest of its id); nothing moves into a scan's folder once its
// deletion has begun; the audit log has a retention of its own; a database of today's schema
// (4) opens and gains the consent columns; a scan's consent is kept and shown.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "files_holding.hpp"
#include "scanstation/server/store.hpp"
#include "test_recording.hpp"
#include "test_store.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
using test::filesHolding;
using test::readyScan;
using test::TempFolder;

constexpr const char* kScan = "5ca77e5ca77e5ca77e5ca77e5ca77e01";
// A measurement as a body's files hold it: its exact text must be nowhere once the scan is gone.
constexpr const char* kStature = "1734.261";

mode_t modeOf(const fs::path& path) {
  struct stat info {};
  EXPECT_EQ(::stat(path.c_str(), &info), 0) << path;
  return info.st_mode & 07777;
}

void runSql(const fs::path& database, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(database.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK) << (message ? message : "");
  sqlite3_free(message);
  sqlite3_close(db);
}

class StorePrivacy : public test::StoreTest {
 protected:
  // A complete folder in a work folder, holding `text` in body/measurements.json.
  fs::path completeFolder(const TemporaryDirectory& work, const std::string& name, const std::string& text) const {
    auto staging = StagingDirectory::create(work.path() / name);
    EXPECT_TRUE(staging);
    EXPECT_TRUE(writeFileAtomically(staging->path() / "measurements.json", text));
    EXPECT_TRUE(staging->commit());
    return work.path() / name;
  }

  // A new garment of `scanId` whose files and parameters hold `text`.
  Status commitGarment(const std::string& scanId, const std::string& garmentId, const std::string& text) {
    auto work = store_->workFolder();
    if (!work) return fail(work.error());
    const GarmentRow row{garmentId, scanId, "t_shirt", R"({"chest": )" + text + "}", "", 1, 1, 1, "", ""};
    return store_->commitGarment(row, completeFolder(*work, garmentId + ".1", text), std::nullopt);
  }
};

TEST_F(StorePrivacy, ItsDataFolderAndDatabaseAreOnlyTheDaemonsToRead) {
  EXPECT_EQ(modeOf(data()), 0700u);
  EXPECT_EQ(modeOf(data() / "scans"), 0700u);
  for (const char* name : {"scans.db", "scans.db-wal", "scans.db-shm"}) {
    ASSERT_TRUE(fs::exists(data() / name)) << name;
    EXPECT_EQ(modeOf(data() / name), 0600u) << name;
  }
  ASSERT_TRUE(store_->insertScan(readyScan(kScan), std::nullopt));
  auto work = store_->workFolder();
  ASSERT_TRUE(work);
  EXPECT_EQ(modeOf(work->path()), 0700u);
  ASSERT_TRUE(store_->moveIntoScan(kScan, completeFolder(*work, "body", "{}"), "body"));
  EXPECT_EQ(modeOf(store_->scanFolder(kScan)), 0700u);
  EXPECT_EQ(modeOf(store_->scanFolder(kScan) / "body"), 0700u);
  EXPECT_EQ(modeOf(store_->scanFolder(kScan) / "body" / "measurements.json"), 0600u);
  ASSERT_TRUE(commitGarment(kScan, "00000000000000aa", "1"));
  EXPECT_EQ(modeOf(store_->scanFolder(kScan) / "garments"), 0700u);
  EXPECT_EQ(modeOf(store_->scanFolder(kScan) / "garments" / "00000000000000aa.1" / "measurements.json"), 0600u);
}

TEST_F(StorePrivacy, ALooseDataFolderIsTightenedAtOpen) {
  store_.reset();
  fs::permissions(data(), fs::perms(0755));
  fs::permissions(data() / "scans.db", fs::perms(0644));
  open();
  EXPECT_EQ(modeOf(data()), 0700u);
  EXPECT_EQ(modeOf(data() / "scans.db"), 0600u);
}

TEST_F(StorePrivacy, ADeletedScanLeavesNoReadableByteInAnyFileOfTheDataFolder) {
  ASSERT_TRUE(store_->insertScan(readyScan(kScan), std::string(64, 'a')));
  ASSERT_TRUE(store_->audit({unixMillisecondsNow(), "customer", "scan-created", kScan, "customer"}));
  auto work = store_->workFolder();
  ASSERT_TRUE(work);
  ASSERT_TRUE(store_->moveIntoScan(
      kScan, completeFolder(*work, "body", std::string(R"({"stature": )") + kStature + "}"), "body"));
  ASSERT_TRUE(commitGarment(kScan, "00000000000000aa", kStature));
  // Another customer's scan stays, byte for byte.
  const std::string other = "0000000000000000000000000000beef";
  ASSERT_TRUE(store_->insertScan(readyScan(other), std::nullopt));
  ASSERT_FALSE(filesHolding(data(), kScan).empty()) << "the test must see the id where it is";
  ASSERT_FALSE(filesHolding(data(), kStature).empty());

  ASSERT_TRUE(store_->deleteScan(kScan));
  EXPECT_EQ(fs::file_size(data() / "scans.db-wal"), 0u) << "the WAL is truncated after a deletion";
  EXPECT_EQ(filesHolding(data(), kScan), std::vector<fs::path>{});
  EXPECT_EQ(filesHolding(data(), kStature), std::vector<fs::path>{});
  EXPECT_FALSE(fs::exists(store_->scanFolder(kScan)));
  EXPECT_FALSE(store_->findScan(kScan)->has_value());
  EXPECT_TRUE(store_->listGarments(kScan)->empty());
  EXPECT_TRUE(store_->findScan(other)->has_value());
  // The audit keeps that the scan was, as a digest its customer can match, and that it went.
  ASSERT_TRUE(store_->audit({unixMillisecondsNow(), "customer", "scan-deleted", kScan, "customer"}));
  const auto log = store_->auditLog();
  ASSERT_TRUE(log);
  ASSERT_EQ(log->size(), 2u);
  for (const AuditEntry& entry : *log) EXPECT_EQ(entry.scanId, deletedScanReference(kScan)) << entry.action;
  EXPECT_EQ(filesHolding(data(), kScan), std::vector<fs::path>{});
  // A second deletion finds nothing.
  EXPECT_TRUE(test::failsWith(store_->deleteScan(kScan), ErrorCode::NotFound, {kScan}));
}

TEST_F(StorePrivacy, NothingMovesIntoAScanOnceItsDeletionHasBegun) {
  for (int round = 0; round < 5; ++round) {
    const std::string id = std::string(30, '0') + "0" + std::to_string(round);
    ASSERT_TRUE(store_->insertScan(readyScan(id), std::nullopt));
    // A garment committed again and again from another thread, as fits finishing on the HTTP
    // threads are, until the store refuses: from then on none may land.
    std::atomic<int> committed{0};
    Status refused;
    std::thread fits([&] {
      for (int g = 0;; ++g) {
        char garment[17];
        std::snprintf(garment, sizeof garment, "%016x", g);
        if (Status s = commitGarment(id, garment, "1"); !s) {
          refused = s;
          return;
        }
        ++committed;
      }
    });
    while (committed < 3) std::this_thread::yield();
    ASSERT_TRUE(store_->deleteScan(id));
    fits.join();
    EXPECT_TRUE(test::failsWith(refused, ErrorCode::NotFound, {id})) << "round " << round;
    EXPECT_FALSE(fs::exists(store_->scanFolder(id))) << "round " << round << ": a write landed after the deletion";
    EXPECT_TRUE(store_->listGarments(id)->empty());
  }
  EXPECT_TRUE(fs::is_empty(store_->workPath())) << "refused work goes with its work folder";
  EXPECT_TRUE(fs::is_empty(data() / "scans"));
}

TEST_F(StorePrivacy, AMoveIntoAScanThatIsNotThereLeavesWhatWasToMove) {
  auto work = store_->workFolder();
  ASSERT_TRUE(work);
  const fs::path body = completeFolder(*work, "body", "{}");
  EXPECT_TRUE(test::failsWith(store_->moveIntoScan(kScan, body, "body"), ErrorCode::NotFound, {kScan}));
  EXPECT_TRUE(fs::exists(body));
  EXPECT_FALSE(fs::exists(store_->scanFolder(kScan)));
  ASSERT_TRUE(store_->insertScan(readyScan(kScan), std::nullopt));
  ASSERT_TRUE(store_->moveIntoScan(kScan, body, "body"));
  const fs::path again = completeFolder(*work, "body", "{}");
  EXPECT_TRUE(
      test::failsWith(store_->moveIntoScan(kScan, again, "body"), ErrorCode::InvalidState, {"body", "already there"}));
}

TEST_F(StorePrivacy, AnAuditEntryOfAScanThatIsGoneNeverNamesIt) {
  ASSERT_TRUE(store_->audit({1, "operator", "share-link-created", kScan, "for 900 s"}));
  ASSERT_TRUE(store_->audit({2, "daemon", "started", "", ""}));
  const auto log = store_->auditLog();
  ASSERT_TRUE(log);
  ASSERT_EQ(log->size(), 2u);
  EXPECT_EQ(log->at(0).scanId, deletedScanReference(kScan));
  EXPECT_EQ(log->at(1).scanId, "");
  EXPECT_TRUE(deletedScanReference(kScan).starts_with("sha256:"));
  EXPECT_EQ(deletedScanReference(kScan).size(), 7u + 64u);
}

TEST_F(StorePrivacy, TheAuditLogIsPrunedOfEntriesOlderThanItsRetention) {
  const std::int64_t now = unixMillisecondsNow();
  ASSERT_TRUE(store_->audit({now - 91LL * 24 * 3600 * 1000, "customer", "scan-created", "", "old"}));
  ASSERT_TRUE(store_->audit({now - 1000, "customer", "scan-created", "", "recent"}));
  auto pruned = store_->pruneAudit(std::chrono::hours(24 * 90));
  ASSERT_TRUE(pruned) << pruned.error().message;
  EXPECT_EQ(*pruned, 1u);
  const auto log = store_->auditLog();
  ASSERT_EQ(log->size(), 1u);
  EXPECT_EQ(log->front().detail, "recent");
}

TEST_F(StorePrivacy, AScansConsentIsKeptWithItAndShown) {
  ScanRecord scan = readyScan(kScan);
  scan.consent = {"2026-12", 3600, 1767225600123, true};
  scan.keepFrames = true;
  ASSERT_TRUE(store_->insertScan(scan, std::nullopt));
  open();  // as after a restart
  auto found = store_->findScan(kScan);
  ASSERT_TRUE(found && *found);
  EXPECT_EQ((*found)->consent.version, "2026-12");
  EXPECT_EQ((*found)->consent.retentionSeconds, 3600);
  EXPECT_EQ((*found)->consent.atMs, 1767225600123);
  EXPECT_TRUE((*found)->consent.fieldRecording);
  EXPECT_TRUE((*found)->keepFrames);
  const nlohmann::json shown = scanToJson(**found);
  EXPECT_EQ(shown["consent"], (nlohmann::json{{"version", "2026-12"},
                                              {"retention_seconds", 3600},
                                              {"at", "2026-01-01T00:00:00.123Z"},
                                              {"field_recording", true}}));
  EXPECT_EQ(shown["keep_frames"], true);
  ScanRecord unrecorded = readyScan("x");
  unrecorded.consent = {};
  EXPECT_EQ(scanToJson(unrecorded)["consent"],
            (nlohmann::json{
                {"version", nullptr}, {"retention_seconds", nullptr}, {"at", nullptr}, {"field_recording", false}}));
}

// scans.db as today's daemon (schema 4) leaves it: a customer scan, a test scan, and the audit
// of a scan deleted before the audit stopped naming deleted scans.
TEST(StoreSchema4, OpensAndRecordsConsentsItDidNotKeepAndForgetsIdsOfDeletedScans) {
  TempFolder temp;
  const fs::path data = temp.path() / "data";
  fs::create_directories(data / "scans");
  runSql(data / "scans.db", R"sql(
    CREATE TABLE scans (id TEXT PRIMARY KEY, kind TEXT NOT NULL, state TEXT NOT NULL, stage TEXT NOT NULL DEFAULT '',
      progress REAL NOT NULL DEFAULT 0, failure TEXT NOT NULL DEFAULT '', created_at_ms INTEGER NOT NULL, updated_at_ms INTEGER NOT NULL);
    CREATE TABLE sessions (token_sha256 TEXT PRIMARY KEY, scan_id TEXT NOT NULL REFERENCES scans(id) ON DELETE CASCADE,
      created_at_ms INTEGER NOT NULL);
    CREATE TABLE garments (id TEXT PRIMARY KEY, scan_id TEXT NOT NULL REFERENCES scans(id) ON DELETE CASCADE, pattern TEXT NOT NULL,
      parameters TEXT NOT NULL, over TEXT NOT NULL DEFAULT '', revision INTEGER NOT NULL, created_at_ms INTEGER NOT NULL,
      updated_at_ms INTEGER NOT NULL, sketch TEXT NOT NULL DEFAULT '', colour TEXT NOT NULL DEFAULT '');
    CREATE INDEX garments_of_scan ON garments(scan_id);
    CREATE TABLE audit (seq INTEGER PRIMARY KEY AUTOINCREMENT, at_ms INTEGER NOT NULL, actor TEXT NOT NULL, action TEXT NOT NULL,
      scan_id TEXT NOT NULL, detail TEXT NOT NULL);
    INSERT INTO scans VALUES ('00000000000000000000000000000c05', 'customer', 'ready', 'export', 1, '', 1000, 2000);
    INSERT INTO scans VALUES ('000000000000000000000000000007e5', 'test', 'ready', 'export', 1, '', 3000, 4000);
    INSERT INTO audit (at_ms, actor, action, scan_id, detail) VALUES (10, 'customer', 'scan-created', '0000000000000000000000000000de1e', 'customer');
    INSERT INTO audit (at_ms, actor, action, scan_id, detail) VALUES (20, 'customer', 'scan-deleted', '0000000000000000000000000000de1e', 'customer');
    INSERT INTO audit (at_ms, actor, action, scan_id, detail) VALUES (30, 'customer', 'scan-created', '00000000000000000000000000000c05', 'customer');
    PRAGMA user_version=4;
  )sql");
  {
    auto store = Store::open(data, test::storeOptions());
    ASSERT_TRUE(store) << store.error().message;
    auto customer = (*store)->findScan("00000000000000000000000000000c05");
    ASSERT_TRUE(customer && *customer) << "the scan is kept";
    EXPECT_EQ((*customer)->consent.version, "") << "which text was not recorded";
    EXPECT_EQ((*customer)->consent.atMs, 1000) << "consent was given when the scan was made";
    EXPECT_FALSE((*customer)->keepFrames);
    auto test = (*store)->findScan("000000000000000000000000000007e5");
    ASSERT_TRUE(test && *test);
    EXPECT_EQ((*test)->consent.version, kOperatorTestConsent);
    const auto log = (*store)->auditLog();
    ASSERT_TRUE(log);
    ASSERT_EQ(log->size(), 3u);
    EXPECT_EQ(log->at(0).scanId, deletedScanReference("0000000000000000000000000000de1e"));
    EXPECT_EQ(log->at(1).scanId, deletedScanReference("0000000000000000000000000000de1e"));
    EXPECT_EQ(log->at(2).scanId, "00000000000000000000000000000c05") << "a scan that is still there keeps its id";
    ScanRecord scan = readyScan(kScan);
    ASSERT_TRUE((*store)->insertScan(scan, std::nullopt));
  }
  EXPECT_EQ(filesHolding(data, "0000000000000000000000000000de1e"), std::vector<fs::path>{});
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((data / "scans.db").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* version = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &version, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(version), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(version, 0), 6);
  sqlite3_finalize(version);
  sqlite3_close(db);
  auto again = Store::open(data, test::storeOptions());
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ((*(*again)->findScan(kScan))->consent.version, "2026-12");
}

}  // namespace
}  // namespace scanstation::server
