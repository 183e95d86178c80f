// The store keeps every scan's files sealed (docs/encryption-at-rest.md): nothing of a scan in
// plain under scans/<id>/, each file bound to its scan and name, unreadable once its key is
// destroyed or with another station's key; a store of schema 5 has its plaintext sealed at open;
// the work folder, where plaintext lives, is in RAM and emptied as work is kept.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/statfs.h>

#include <linux/magic.h>

#include <fstream>

#include "scanstation/server/store.hpp"
#include "test_recording.hpp"
#include "test_store.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
using test::readyScan;
using test::TempFolder;

constexpr const char* kScan = "5ca77e5ca77e5ca77e5ca77e5ca77e01";
constexpr const char* kOther = "5ca77e5ca77e5ca77e5ca77e5ca77e02";
constexpr const char* kMeasurements = R"({"stature": 1734.261})";
constexpr std::string_view kGlb("glTF\x02\0\0\0 a body", 15);  // a glb's magic, and NULs
constexpr const char* kGarmentId = "00000000000000aa";

std::string contentOf(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<fs::path> filesUnder(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    if (entry.is_regular_file()) files.push_back(entry.path());
  return files;
}

class StoreEncryption : public test::StoreTest {
 protected:
  fs::path folderOf(const std::string& id) const { return data() / "scans" / id; }

  // A ready scan with body/measurements.json and body.glb, kept the way the scan service keeps them.
  void addScan(const std::string& id) {
    ASSERT_TRUE(store_->insertScan(readyScan(id), std::nullopt));
    auto work = store_->workFolder();
    ASSERT_TRUE(work) << work.error().message;
    fs::create_directories(work->path() / "body" / "levels");
    ASSERT_TRUE(writeFileAtomically(work->path() / "body" / "measurements.json", std::string_view(kMeasurements)));
    ASSERT_TRUE(writeFileAtomically(work->path() / "body" / "levels" / "chest.json", std::string_view(kMeasurements)));
    ASSERT_TRUE(store_->moveIntoScan(id, work->path() / "body", "body"));
    ASSERT_TRUE(writeFileAtomically(work->path() / "body.glb", kGlb));
    ASSERT_TRUE(store_->moveIntoScan(id, work->path() / "body.glb", "body.glb"));
    EXPECT_TRUE(fs::is_empty(work->path())) << "what was kept is sealed, and its plain copy gone at once";
  }
  void sql(const std::string& statement) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((data() / "scans.db").c_str(), &db), SQLITE_OK);
    char* message = nullptr;
    EXPECT_EQ(sqlite3_exec(db, statement.c_str(), nullptr, nullptr, &message), SQLITE_OK) << (message ? message : "");
    sqlite3_free(message);
    sqlite3_close(db);
  }
};

TEST_F(StoreEncryption, EveryFileOfAScanIsSealedAndReadsBackWhole) {
  addScan(kScan);
  const auto files = filesUnder(folderOf(kScan));
  ASSERT_EQ(files.size(), 3u);
  for (const fs::path& file : files) {
    const std::string bytes = contentOf(file);
    EXPECT_TRUE(bytes.starts_with("SSENC1")) << file;
    EXPECT_EQ(bytes.find("1734.261"), std::string::npos) << file << " holds the stature in plain";
    EXPECT_EQ(bytes.find("glTF"), std::string::npos) << file << " holds the glb's magic in plain";
  }
  EXPECT_EQ(store_->readScanFile(kScan, "body/measurements.json").value(), kMeasurements);
  EXPECT_EQ(store_->readScanFile(kScan, "body.glb").value(), std::string(kGlb));
  auto body = store_->openScanFolder(kScan, "body");
  ASSERT_TRUE(body) << body.error().message;
  EXPECT_EQ(contentOf(body->path() / "measurements.json"), kMeasurements);
  EXPECT_EQ(contentOf(body->path() / "levels" / "chest.json"), kMeasurements);
}

TEST_F(StoreEncryption, AGarmentsRevisionIsSealedUnderItsFinalName) {
  addScan(kScan);
  auto work = store_->workFolder();
  ASSERT_TRUE(work);
  fs::create_directories(work->path() / "staged");
  ASSERT_TRUE(writeFileAtomically(work->path() / "staged" / "garment.glb", kGlb));
  const GarmentRow row{kGarmentId, kScan, "t_shirt", "{}", "", 1, 1, 1, "", ""};
  ASSERT_TRUE(store_->commitGarment(row, work->path() / "staged", std::nullopt));
  EXPECT_TRUE(contentOf(store_->garmentFolder(row) / "garment.glb").starts_with("SSENC1"));
  EXPECT_EQ(store_->readScanFile(kScan, Store::garmentPath(row) / "garment.glb").value(), std::string(kGlb));
  auto opened = store_->openScanFolder(kScan, Store::garmentPath(row));
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_EQ(contentOf(opened->path() / "garment.glb"), std::string(kGlb));
}

TEST_F(StoreEncryption, AFileCopiedToAnotherScanOrRenamedDoesNotOpen) {
  addScan(kScan);
  addScan(kOther);
  fs::copy_file(folderOf(kScan) / "body.glb", folderOf(kOther) / "body.glb", fs::copy_options::overwrite_existing);
  EXPECT_TRUE(test::failsWith(store_->readScanFile(kOther, "body.glb"), ErrorCode::Corrupt, {kOther, "body.glb"}));
  fs::rename(folderOf(kScan) / "body" / "measurements.json", folderOf(kScan) / "body" / "shown.json");
  EXPECT_TRUE(test::failsWith(store_->readScanFile(kScan, "body/shown.json"), ErrorCode::Corrupt, {"shown.json"}));
  EXPECT_TRUE(test::failsWith(store_->readScanFile(kScan, "../x"), ErrorCode::InvalidInput, {}));
}

TEST_F(StoreEncryption, WithItsWrappedKeyDestroyedAScansFilesDoNotOpen) {
  addScan(kScan);
  sql(std::string("UPDATE scans SET wrapped_key = NULL WHERE id = '") + kScan + "'");
  EXPECT_TRUE(
      test::failsWith(store_->readScanFile(kScan, "body.glb"), ErrorCode::Corrupt, {kScan, "key was destroyed"}));
  EXPECT_TRUE(test::failsWith(store_->openScanFolder(kScan, "body"), ErrorCode::Corrupt, {kScan}));
  // At the next start that is a deletion a crash interrupted: it is finished.
  open();
  EXPECT_FALSE(store_->findScan(kScan).value());
  EXPECT_FALSE(fs::exists(folderOf(kScan)));
}

TEST_F(StoreEncryption, ADeletionLeavesNoCopyOfTheWrappedKey) {
  addScan(kScan);
  std::vector<std::byte> wrapped;
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((data() / "scans.db").c_str(), &db), SQLITE_OK);
    sqlite3_stmt* select = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT wrapped_key FROM scans", -1, &select, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_step(select), SQLITE_ROW);
    const auto* p = static_cast<const std::byte*>(sqlite3_column_blob(select, 0));
    wrapped.assign(p, p + sqlite3_column_bytes(select, 0));
    sqlite3_finalize(select);
    sqlite3_close(db);
  }
  ASSERT_EQ(wrapped.size(), 73u);
  ASSERT_TRUE(store_->deleteScan(kScan));
  const std::string needle(reinterpret_cast<const char*>(wrapped.data()), wrapped.size());
  for (const char* name : {"scans.db", "scans.db-wal"})
    EXPECT_EQ(contentOf(data() / name).find(needle), std::string::npos)
        << name << " still holds the deleted scan's key";
}

TEST_F(StoreEncryption, AStoreOpenedWithAnotherStationKeyIsRefusedClearly) {
  addScan(kScan);
  store_.reset();
  auto other = Store::open(data(), test::storeOptions(std::byte{0x11}));
  EXPECT_TRUE(test::failsWith(other, ErrorCode::Corrupt, {"scans.db", "another station key"}));
  open();
  EXPECT_EQ(store_->readScanFile(kScan, "body.glb").value(), std::string(kGlb)) << "its own key still opens it";
}

TEST_F(StoreEncryption, AStoreOfSchemaFiveHasItsFilesSealedInPlace) {
  addScan(kScan);
  store_.reset();
  // Back to what a daemon before encryption left: no keys, schema 5, files in plain.
  sql("ALTER TABLE scans DROP COLUMN wrapped_key; PRAGMA user_version = 5");
  fs::remove_all(folderOf(kScan));
  fs::create_directories(folderOf(kScan) / "body");
  ASSERT_TRUE(writeFileAtomically(folderOf(kScan) / "body" / "measurements.json", std::string_view(kMeasurements)));
  ASSERT_TRUE(writeFileAtomically(folderOf(kScan) / "body.glb", kGlb));
  fs::create_directories(data() / "work" / "work-1");
  ASSERT_TRUE(writeFileAtomically(data() / "work" / "work-1" / "frame.png", std::string_view("\x89PNG")));
  open();
  EXPECT_EQ(store_->recovery().sealedPlainFiles, 2u);
  for (const fs::path& file : filesUnder(folderOf(kScan))) {
    EXPECT_TRUE(contentOf(file).starts_with("SSENC1")) << file;
    EXPECT_EQ(contentOf(file).find("1734.261"), std::string::npos) << file;
  }
  EXPECT_FALSE(fs::exists(data() / "work")) << "the old work folder, on disk, held plaintext";
  EXPECT_EQ(store_->readScanFile(kScan, "body/measurements.json").value(), kMeasurements);
  EXPECT_EQ(store_->readScanFile(kScan, "body.glb").value(), std::string(kGlb));
  open();
  EXPECT_EQ(store_->recovery().sealedPlainFiles, 0u) << "sealed once";
}

TEST_F(StoreEncryption, TheWorkFolderIsInRamAndEmptiedAtOpen) {
  struct statfs filesystem {};
  ASSERT_EQ(::statfs(store_->workPath().c_str(), &filesystem), 0);
  EXPECT_TRUE(filesystem.f_type == TMPFS_MAGIC || filesystem.f_type == RAMFS_MAGIC);
  EXPECT_FALSE(store_->workPath().string().starts_with(data().string())) << "plaintext never on the data folder's disk";
  auto work = store_->workFolder();
  ASSERT_TRUE(work);
  ASSERT_TRUE(writeFileAtomically(work->path() / "frame.png", std::string_view("\x89PNG")));
  const fs::path left = work->path();
  open();  // as after a crash: the work folder still there
  EXPECT_FALSE(fs::exists(left));
  EXPECT_TRUE(fs::is_empty(store_->workPath()));
}

TEST_F(StoreEncryption, AWorkFolderOnADiskIsRefusedNamingIt) {
  store_.reset();
  const fs::path disk = temp_.path() / "on-disk";
  auto refused = Store::open(temp_.path() / "other", {test::testStationKey(), disk});
  EXPECT_TRUE(
      test::failsWith(refused, ErrorCode::InvalidInput, {disk.string(), "not on tmpfs or ramfs", "[store] work"}));
}

TEST_F(StoreEncryption, NothingIsKeptForAScanBeingDeletedOrGone) {
  auto work = store_->workFolder();
  ASSERT_TRUE(work);
  ASSERT_TRUE(writeFileAtomically(work->path() / "body.glb", kGlb));
  EXPECT_TRUE(test::failsWith(store_->moveIntoScan(kScan, work->path() / "body.glb", "body.glb"), ErrorCode::NotFound,
                              {kScan}));
  EXPECT_TRUE(fs::exists(work->path() / "body.glb")) << "refused: it stays where it was";
  EXPECT_FALSE(fs::exists(folderOf(kScan)));
}

}  // namespace
}  // namespace scanstation::server
