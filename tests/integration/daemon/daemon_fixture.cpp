#include "daemon_fixture.hpp"

namespace scanstation::test {

namespace fs = std::filesystem;

StartedScanResponse DaemonTest::postScan(const DaemonProcess& daemon) {
  auto response =
      daemon.client().Post("/api/v1/scans", R"({"consent": true, "consent_version": "2026-12"})", "application/json");
  StartedScanResponse started;
  if (!response) {
    ADD_FAILURE() << "POST /api/v1/scans: no response: " << httplib::to_string(response.error());
    return started;
  }
  EXPECT_EQ(response->status, 202) << response->body;
  EXPECT_TRUE(conformsToApi("POST", "/api/v1/scans", response->status, response->body));
  const auto body = nlohmann::json::parse(response->body, nullptr, false);
  if (response->status == 202 && body.is_object()) {
    started.id = body["scan"]["id"];
    started.token = body.value("token", "");
  }
  return started;
}

void DaemonWithAScan::SetUp() {
  daemon_ = start(daemonSettings());
  ASSERT_TRUE(daemon_->running()) << daemon_->log();
  events_ = std::make_unique<EventStream>(daemon_->port());
  ASSERT_TRUE(events_->open());
  scan_ = postScan(*daemon_);
  const auto end = events_->waitForScanEnd(scan_.id);
  ASSERT_TRUE(end.has_value());
  ASSERT_EQ(end->data["state"], "ready") << daemon_->log();
}

nlohmann::json parse(const httplib::Result& response) {
  return response ? nlohmann::json::parse(response->body, nullptr, false) : nlohmann::json();
}

std::size_t DaemonTest::rowsOfScan(const std::string& id) const {
  sqlite3* db = nullptr;
  const fs::path file = dataFolder() / "scans.db";
  EXPECT_EQ(sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK) << file;
  std::size_t rows = 0;
  for (const char* sql : {"SELECT count(*) FROM scans WHERE id = ?", "SELECT count(*) FROM sessions WHERE scan_id = ?",
                          "SELECT count(*) FROM garments WHERE scan_id = ?"}) {
    sqlite3_stmt* statement = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &statement, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    sqlite3_bind_text(statement, 1, id.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(statement) == SQLITE_ROW) rows += std::size_t(sqlite3_column_int64(statement, 0));
    sqlite3_finalize(statement);
  }
  sqlite3_close_v2(db);
  return rows;
}

std::vector<fs::path> DaemonTest::halfWritten() const {
  std::vector<fs::path> found;
  for (const auto& entry : fs::recursive_directory_iterator(dataFolder() / "scans")) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(".") || name.find(".tmp-") != std::string::npos || name.find(".partial-") != std::string::npos)
      found.push_back(entry.path());
  }
  return found;
}

}  // namespace scanstation::test
