#include "scanstation/server/store.hpp"

#include <sqlite3.h>

#include <chrono>
#include <set>


namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
constexpr int kSchemaVersion = 4;  // 2: garments; 3: sketched garments' outlines; 4: garments' colours
constexpr int kGarmentsSchemaVersion = 2;
constexpr int kColoursSchemaVersion = 4;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS scans (
  id TEXT PRIMARY KEY,
  kind TEXT NOT NULL,
  state TEXT NOT NULL,
  stage TEXT NOT NULL DEFAULT '',
  progress REAL NOT NULL DEFAULT 0,
  failure TEXT NOT NULL DEFAULT '',
  created_at_ms INTEGER NOT NULL,
  updated_at_ms INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS sessions (
  token_sha256 TEXT PRIMARY KEY,
  scan_id TEXT NOT NULL REFERENCES scans(id) ON DELETE CASCADE,
  created_at_ms INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS garments (
  id TEXT PRIMARY KEY,
  scan_id TEXT NOT NULL REFERENCES scans(id) ON DELETE CASCADE,
  pattern TEXT NOT NULL,
  parameters TEXT NOT NULL,
  over TEXT NOT NULL DEFAULT '',
  revision INTEGER NOT NULL,
  created_at_ms INTEGER NOT NULL,
  updated_at_ms INTEGER NOT NULL,
  sketch TEXT NOT NULL DEFAULT '',
  colour TEXT NOT NULL DEFAULT ''
);
CREATE INDEX IF NOT EXISTS garments_of_scan ON garments(scan_id);
CREATE TABLE IF NOT EXISTS audit (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  at_ms INTEGER NOT NULL,
  actor TEXT NOT NULL,
  action TEXT NOT NULL,
  scan_id TEXT NOT NULL,
  detail TEXT NOT NULL
);
)sql";

// One prepared statement; finalised on destruction. Binds are 1-based, as in SQLite.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) { rc_ = sqlite3_prepare_v2(db, sql, -1, &statement_, nullptr); }
  ~Statement() { sqlite3_finalize(statement_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, const std::string& text) {
    if (rc_ == SQLITE_OK) rc_ = sqlite3_bind_text(statement_, index, text.c_str(), int(text.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int index, std::int64_t value) {
    if (rc_ == SQLITE_OK) rc_ = sqlite3_bind_int64(statement_, index, value);
    return *this;
  }
  Statement& bind(int index, double value) {
    if (rc_ == SQLITE_OK) rc_ = sqlite3_bind_double(statement_, index, value);
    return *this;
  }
  // A row is there (true), the statement is done (false), or it failed.
  Result<bool> step() {
    if (rc_ != SQLITE_OK) return fail(error());
    const int rc = sqlite3_step(statement_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    rc_ = rc;
    return fail(error());
  }
  Status run() {
    auto row = step();
    if (!row) return fail(row.error());
    return {};
  }
  std::string text(int column) const {
    const auto* p = sqlite3_column_text(statement_, column);
    return p ? std::string(reinterpret_cast<const char*>(p), std::size_t(sqlite3_column_bytes(statement_, column))) : "";
  }
  std::int64_t integer(int column) const { return sqlite3_column_int64(statement_, column); }
  double real(int column) const { return sqlite3_column_double(statement_, column); }

 private:
  Error error() const { return Error{ErrorCode::Io, std::string("scans.db: ") + sqlite3_errmsg(db_)}; }
  sqlite3* db_;
  sqlite3_stmt* statement_ = nullptr;
  int rc_ = SQLITE_OK;
};

// The columns that change as a scan goes on (state, stage, progress, failure, updated_at_ms),
// bound from position `first` on.
Statement& bindProgress(Statement& statement, int first, const ScanRecord& scan) {
  return statement.bind(first, std::string(toString(scan.state)))
      .bind(first + 1, scan.stage)
      .bind(first + 2, scan.progress)
      .bind(first + 3, scan.failure)
      .bind(first + 4, scan.updatedAtMs);
}

constexpr const char* kScanColumns = "id, kind, state, stage, progress, failure, created_at_ms, updated_at_ms";

Result<ScanRecord> scanFromRow(const Statement& row) {
  ScanRecord scan;
  scan.id = row.text(0);
  const auto kind = scanKindFromString(row.text(1));
  const auto state = scanStateFromString(row.text(2));
  if (!kind || !state)
    return fail(ErrorCode::Corrupt, "scans.db: scan " + scan.id + " has kind '" + row.text(1) + "' and state '" +
                                        row.text(2) + "', which this daemon does not know");
  scan.kind = *kind;
  scan.state = *state;
  scan.stage = row.text(3);
  scan.progress = row.real(4);
  scan.failure = row.text(5);
  scan.createdAtMs = row.integer(6);
  scan.updatedAtMs = row.integer(7);
  return scan;
}

constexpr const char* kGarmentColumns = "id, scan_id, pattern, parameters, over, revision, created_at_ms, updated_at_ms, sketch, colour";

GarmentRow garmentFromRow(const Statement& row) {
  return {row.text(0), row.text(1), row.text(2), row.text(3), row.text(4), row.integer(5), row.integer(6), row.integer(7), row.text(8), row.text(9)};
}

// Staging folders (".NAME.partial-..."), folders being deleted (".deleting-...") and temp
// files ("NAME.tmp-...") are never complete: none of them is ever served or kept.
bool isLeftover(const fs::path& entry) {
  const std::string name = entry.filename().string();
  return name.starts_with(".") || name.find(".tmp-") != std::string::npos;
}

std::size_t removeLeftoversIn(const fs::path& folder) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (isLeftover(entry.path()) && fs::remove_all(entry.path(), ec) > 0) ++removed;
  return removed;
}

}  // namespace

std::int64_t unixMillisecondsNow() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Store::Store(fs::path dataFolder, sqlite3* db) : dataFolder_(std::move(dataFolder)), db_(db) {}

Store::~Store() { sqlite3_close_v2(db_); }

Result<std::unique_ptr<Store>> Store::open(const fs::path& dataFolder) {
  std::error_code ec;
  fs::create_directories(dataFolder / "scans", ec);
  if (ec) return fail(ErrorCode::Io, (dataFolder / "scans").string() + ": cannot create: " + ec.message());
  const fs::path file = dataFolder / "scans.db";
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr) !=
      SQLITE_OK) {
    std::string message = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close_v2(db);
    return fail(ErrorCode::Io, file.string() + ": cannot open: " + message);
  }
  auto store = std::unique_ptr<Store>(new Store(dataFolder, db));
  sqlite3_busy_timeout(db, 5000);
  // WAL: readers never wait for the writer; synchronous=FULL: a committed change survives a
  // power cut, which a customer's deletion must.
  for (const char* pragma : {"PRAGMA journal_mode=WAL", "PRAGMA synchronous=FULL", "PRAGMA foreign_keys=ON"})
    if (auto ok = store->execute(pragma); !ok) return fail(ok.error());
  std::int64_t found = 0;
  {
    Statement version(db, "PRAGMA user_version");
    auto row = version.step();
    if (!row) return fail(row.error());
    found = version.integer(0);
  }
  if (found > kSchemaVersion)
    return fail(ErrorCode::Unsupported, file.string() + ": schema version " + std::to_string(found) +
                                            " is newer than this daemon's " + std::to_string(kSchemaVersion));
  // The schema and any move from an older one in one transaction: a crash half-way leaves the
  // database as it was, never with a column added and its version not moved on.
  if (auto ok = store->execute("BEGIN IMMEDIATE"); !ok) return fail(ok.error());
  if (auto ok = store->execute(kSchema); !ok) return fail(ok.error());
  // A garments table made before sketched garments has no outlines: its garments are all pattern
  // ones; one made before colours could be chosen has garments in their patterns' own.
  if (found == kGarmentsSchemaVersion)
    if (auto ok = store->execute("ALTER TABLE garments ADD COLUMN sketch TEXT NOT NULL DEFAULT ''"); !ok) return fail(ok.error());
  if (found >= kGarmentsSchemaVersion && found < kColoursSchemaVersion)
    if (auto ok = store->execute("ALTER TABLE garments ADD COLUMN colour TEXT NOT NULL DEFAULT ''"); !ok) return fail(ok.error());
  if (auto ok = store->execute("PRAGMA user_version=" + std::to_string(kSchemaVersion)); !ok) return fail(ok.error());
  if (auto ok = store->execute("COMMIT"); !ok) return fail(ok.error());
  if (auto ok = store->recover(); !ok) return fail(ok.error());
  return store;
}

Status Store::execute(const std::string& sql) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) == SQLITE_OK) return {};
  std::string text = message ? message : sqlite3_errmsg(db_);
  sqlite3_free(message);
  return fail(ErrorCode::Io, "scans.db: " + text);
}

Status Store::recover() {
  auto scans = listScans();
  if (!scans) return fail(scans.error());
  for (ScanRecord& scan : *scans) {
    if (!isRunning(scan.state)) continue;
    scan.failure = "interrupted by a restart of the daemon during " + std::string(toString(scan.state));
    scan.state = ScanState::Failed;
    scan.updatedAtMs = unixMillisecondsNow();
    if (auto ok = updateScan(scan); !ok) return ok;
    if (auto ok = removeScanFiles(scan.id); !ok) return ok;
    ++recovery_.interruptedScans;
  }
  const fs::path root = dataFolder_ / "scans";
  recovery_.removedLeftovers += removeLeftoversIn(root);
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(root, ec)) {
    const std::string id = entry.path().filename().string();
    auto scan = findScan(id);
    if (!scan) return fail(scan.error());
    if (!*scan) {
      // A folder of no scan: its row was deleted (or never written) just before a crash.
      fs::remove_all(entry.path(), ec);
      ++recovery_.removedLeftovers;
      continue;
    }
    recovery_.removedLeftovers += removeLeftoversIn(entry.path());
    if (auto ok = removeStaleGarmentFolders(id); !ok) return ok;
  }
  return {};
}

Status Store::removeStaleGarmentFolders(const std::string& scanId) {
  auto garments = listGarments(scanId);
  if (!garments) return fail(garments.error());
  std::set<fs::path> current;
  for (const GarmentRow& g : *garments) current.insert(garmentFolder(g));
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(scanFolder(scanId) / "garments", ec))
    if (!current.contains(entry.path())) {
      // Staging leftovers, and revisions a crash left behind (new ones never recorded, old ones not yet removed).
      fs::remove_all(entry.path(), ec);
      ++recovery_.removedLeftovers;
    }
  return {};
}

fs::path Store::garmentFolder(const GarmentRow& garment) const {
  return scanFolder(garment.scanId) / "garments" / (garment.id + "." + std::to_string(garment.revision));
}

Status Store::insertGarment(const GarmentRow& g) {
  std::lock_guard lock(mutex_);
  Statement insert(db_, "INSERT INTO garments (id, scan_id, pattern, parameters, over, revision, created_at_ms, updated_at_ms, sketch, colour) "
                        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  return insert.bind(1, g.id).bind(2, g.scanId).bind(3, g.pattern).bind(4, g.parameters).bind(5, g.over).bind(6, g.revision)
      .bind(7, g.createdAtMs).bind(8, g.updatedAtMs).bind(9, g.sketch).bind(10, g.colour).run();
}

Status Store::updateGarment(const GarmentRow& g) {
  std::lock_guard lock(mutex_);
  Statement update(db_, "UPDATE garments SET parameters = ?, sketch = ?, colour = ?, revision = ?, updated_at_ms = ? WHERE scan_id = ? AND id = ?");
  return update.bind(1, g.parameters).bind(2, g.sketch).bind(3, g.colour).bind(4, g.revision).bind(5, g.updatedAtMs).bind(6, g.scanId)
      .bind(7, g.id).run();
}

Status Store::deleteGarment(const std::string& scanId, const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement remove(db_, "DELETE FROM garments WHERE scan_id = ? AND id = ?");
  return remove.bind(1, scanId).bind(2, id).run();
}

Result<std::optional<GarmentRow>> Store::findGarment(const std::string& scanId, const std::string& id) const {
  std::lock_guard lock(mutex_);
  Statement select(db_, (std::string("SELECT ") + kGarmentColumns + " FROM garments WHERE scan_id = ? AND id = ?").c_str());
  select.bind(1, scanId).bind(2, id);
  auto row = select.step();
  if (!row) return fail(row.error());
  if (!*row) return std::optional<GarmentRow>();
  return std::optional<GarmentRow>(garmentFromRow(select));
}

Result<std::vector<GarmentRow>> Store::listGarments(const std::string& scanId) const {
  std::lock_guard lock(mutex_);
  Statement select(db_, (std::string("SELECT ") + kGarmentColumns + " FROM garments WHERE scan_id = ? ORDER BY created_at_ms, rowid").c_str());
  select.bind(1, scanId);
  std::vector<GarmentRow> garments;
  for (;;) {
    auto row = select.step();
    if (!row) return fail(row.error());
    if (!*row) return garments;
    garments.push_back(garmentFromRow(select));
  }
}

Status Store::insertScan(const ScanRecord& scan, const std::optional<std::string>& tokenHash) {
  std::lock_guard lock(mutex_);
  if (auto ok = execute("BEGIN IMMEDIATE"); !ok) return ok;
  Statement insert(db_, "INSERT INTO scans (id, kind, created_at_ms, state, stage, progress, failure, updated_at_ms) "
                        "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  insert.bind(1, scan.id).bind(2, std::string(toString(scan.kind))).bind(3, scan.createdAtMs);
  Status ok = bindProgress(insert, 4, scan).run();
  if (ok && tokenHash) {
    Statement session(db_, "INSERT INTO sessions (token_sha256, scan_id, created_at_ms) VALUES (?, ?, ?)");
    ok = session.bind(1, *tokenHash).bind(2, scan.id).bind(3, scan.createdAtMs).run();
  }
  if (!ok) {
    (void)execute("ROLLBACK");
    return ok;
  }
  return execute("COMMIT");
}

Status Store::updateScan(const ScanRecord& scan) {
  std::lock_guard lock(mutex_);
  Statement update(db_, "UPDATE scans SET state = ?, stage = ?, progress = ?, failure = ?, updated_at_ms = ? WHERE id = ?");
  return bindProgress(update, 1, scan).bind(6, scan.id).run();
}

Result<std::optional<ScanRecord>> Store::findScan(const std::string& id) const {
  std::lock_guard lock(mutex_);
  Statement select(db_, (std::string("SELECT ") + kScanColumns + " FROM scans WHERE id = ?").c_str());
  select.bind(1, id);
  auto row = select.step();
  if (!row) return fail(row.error());
  if (!*row) return std::optional<ScanRecord>();
  auto scan = scanFromRow(select);
  if (!scan) return fail(scan.error());
  return std::optional<ScanRecord>(std::move(*scan));
}

Result<std::vector<ScanRecord>> Store::listScans() const {
  std::lock_guard lock(mutex_);
  Statement select(db_, (std::string("SELECT ") + kScanColumns + " FROM scans ORDER BY created_at_ms DESC").c_str());
  std::vector<ScanRecord> scans;
  for (;;) {
    auto row = select.step();
    if (!row) return fail(row.error());
    if (!*row) return scans;
    auto scan = scanFromRow(select);
    if (!scan) return fail(scan.error());
    scans.push_back(std::move(*scan));
  }
}

Result<std::optional<std::string>> Store::scanOfToken(const std::string& tokenHash) const {
  std::lock_guard lock(mutex_);
  Statement select(db_, "SELECT scan_id FROM sessions WHERE token_sha256 = ?");
  select.bind(1, tokenHash);
  auto row = select.step();
  if (!row) return fail(row.error());
  if (!*row) return std::optional<std::string>();
  return std::optional<std::string>(select.text(0));
}

Status Store::removeScanFiles(const std::string& id) const {
  const fs::path folder = scanFolder(id);
  std::error_code ec;
  if (!fs::exists(folder, ec)) return {};
  // Renamed first, so that a crash half-way through the removal leaves a leftover that the
  // next start removes, never a scan folder with some of its files.
  const fs::path doomed = folder.parent_path() / (".deleting-" + id);
  fs::rename(folder, doomed, ec);
  if (ec) return fail(ErrorCode::Io, folder.string() + ": cannot remove: " + ec.message());
  fs::remove_all(doomed, ec);
  if (ec) return fail(ErrorCode::Io, doomed.string() + ": cannot remove: " + ec.message());
  return {};
}

Status Store::deleteScan(const std::string& id) {
  if (auto ok = removeScanFiles(id); !ok) return ok;
  std::lock_guard lock(mutex_);
  // The token and the garments' rows go with their scan (ON DELETE CASCADE).
  Statement remove(db_, "DELETE FROM scans WHERE id = ?");
  return remove.bind(1, id).run();
}

Status Store::audit(const AuditEntry& entry) {
  std::lock_guard lock(mutex_);
  Statement insert(db_, "INSERT INTO audit (at_ms, actor, action, scan_id, detail) VALUES (?, ?, ?, ?, ?)");
  return insert.bind(1, entry.atMs).bind(2, entry.actor).bind(3, entry.action).bind(4, entry.scanId).bind(5, entry.detail).run();
}

Result<std::vector<AuditEntry>> Store::auditLog() const {
  std::lock_guard lock(mutex_);
  Statement select(db_, "SELECT at_ms, actor, action, scan_id, detail FROM audit ORDER BY seq");
  std::vector<AuditEntry> entries;
  for (;;) {
    auto row = select.step();
    if (!row) return fail(row.error());
    if (!*row) return entries;
    entries.push_back({select.integer(0), select.text(1), select.text(2), select.text(3), select.text(4)});
  }
}

}  // namespace scanstation::server
