// The store's garment rows: a sketched garment's outline and a chosen colour kept with its row, and
// databases made before sketched garments (schema 2) and before colours (schema 3) opened and moved
// on, their garments kept as they were: pattern garments, in their patterns' own colours; one made
// before garments (schema 1) gains their table.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "scanstation/server/store.hpp"
#include "test_recording.hpp"
#include "test_store.hpp"

namespace scanstation::server {
namespace {

constexpr const char* kScan = "0123456789abcdef0123456789abcdef";

// scans.db as a daemon of schema 1 (no garments yet), 2 or 3 left it: a ready scan, wearing one
// t-shirt where there were garments.
void writeOldDatabase(const std::filesystem::path& dataFolder, int schema) {
  std::filesystem::create_directories(dataFolder / "scans" / kScan);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dataFolder / "scans.db").c_str(), &db), SQLITE_OK);
  const std::string sql = std::string(R"sql(
    CREATE TABLE scans (id TEXT PRIMARY KEY, kind TEXT NOT NULL, state TEXT NOT NULL, stage TEXT NOT NULL DEFAULT '',
                        progress REAL NOT NULL DEFAULT 0, failure TEXT NOT NULL DEFAULT '', created_at_ms INTEGER NOT NULL,
                        updated_at_ms INTEGER NOT NULL);
    PRAGMA user_version=)sql") +
                          std::to_string(schema) + R"sql(;
    INSERT INTO scans VALUES (')sql" +
                          kScan + R"sql(', 'customer', 'ready', 'body', 1, '', 1, 2);
  )sql" +
                          (schema < 2 ? ""
                                      : std::string(R"sql(
    CREATE TABLE garments (id TEXT PRIMARY KEY, scan_id TEXT NOT NULL REFERENCES scans(id) ON DELETE CASCADE, pattern TEXT NOT NULL,
                           parameters TEXT NOT NULL, over TEXT NOT NULL DEFAULT '', revision INTEGER NOT NULL,
                           created_at_ms INTEGER NOT NULL, updated_at_ms INTEGER NOT NULL)sql") +
                                            (schema >= 3 ? ", sketch TEXT NOT NULL DEFAULT ''" : "") + R"sql();
    INSERT INTO garments (id, scan_id, pattern, parameters, over, revision, created_at_ms, updated_at_ms)
      VALUES ('00000000000000aa', ')sql" + kScan +
                                            R"sql(', 't_shirt', '{"ease": 20}', '', 1, 3, 3);
  )sql");
  char* message = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK) << (message ? message : "");
  sqlite3_free(message);
  sqlite3_close(db);
}

// A garment's revision committed as the garment service commits it: its folder made whole in a
// work folder, then moved in with its row.
Status commitGarment(Store& store, const GarmentRow& garment, const std::optional<GarmentRow>& replaced) {
  auto work = store.workFolder();
  if (!work) return fail(work.error());
  const std::filesystem::path folder = work->path() / "revision";
  auto staging = StagingDirectory::create(folder);
  if (!staging) return fail(staging.error());
  if (Status s = writeFileAtomically(staging->path() / "garment.json", std::string_view("{}")); !s) return s;
  if (Status s = staging->commit(); !s) return s;
  return store.commitGarment(garment, folder, replaced);
}

class OldStore : public testing::TestWithParam<int> {};

TEST_P(OldStore, OpensAndKeepsItsGarmentsThenSketchedGarmentsOutlinesAndColours) {
  test::TempFolder temp;
  const std::filesystem::path data = temp.path() / "data";
  writeOldDatabase(data, GetParam());
  auto store = Store::open(data, test::storeOptions());
  ASSERT_TRUE(store) << store.error().message;

  auto old = (*store)->findGarment(kScan, "00000000000000aa");
  ASSERT_TRUE(old) << old.error().message;
  const bool hadGarments = GetParam() >= 2;
  ASSERT_EQ(old->has_value(), hadGarments);
  if (hadGarments) {
    EXPECT_EQ((*old)->pattern, "t_shirt");
    EXPECT_FALSE((*old)->sketched()) << "an old garment is a pattern garment";
    EXPECT_EQ((*old)->colour, "") << "in its pattern's own colour";
  }

  GarmentRow skirt{
      "00000000000000bb",         kScan,    "sketched_skirt", R"({"density": 2, "tension": 0.8})", "", 1, 4, 4,
      R"({"category": "skirt"})", "#aa0000"};
  ASSERT_TRUE(commitGarment(**store, skirt, std::nullopt));
  GarmentRow changed = skirt;
  changed.sketch = R"({"category": "skirt", "tension": 0.5})";
  changed.colour = "#00aa00";
  changed.revision = 2;
  ASSERT_TRUE(commitGarment(**store, changed, skirt));
  EXPECT_FALSE(std::filesystem::exists((*store)->garmentFolder(skirt))) << "the revision before goes";
  skirt = changed;
  EXPECT_TRUE(std::filesystem::exists((*store)->garmentFolder(skirt) / "garment.json"));
  auto rows = (*store)->listGarments(kScan);
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->size(), hadGarments ? 2u : 1u);
  EXPECT_EQ(rows->back().sketch, skirt.sketch);
  EXPECT_EQ(rows->back().colour, "#00aa00");
  EXPECT_EQ(rows->back().revision, 2);
  EXPECT_TRUE(rows->back().sketched());

  // Opened again, as the daemon's next start does: nothing to move on.
  store->reset();
  auto again = Store::open(data, test::storeOptions());
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ((*(*again)->findGarment(kScan, "00000000000000bb"))->colour, "#00aa00");
}

INSTANTIATE_TEST_SUITE_P(Schemas, OldStore, testing::Values(1, 2, 3), [](const testing::TestParamInfo<int>& schema) {
  return "schema" + std::to_string(schema.param);
});

}  // namespace
}  // namespace scanstation::server
