#include "scanstation/server/store.hpp"

#include <linux/magic.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/statfs.h>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>

#include "scanstation/common/logging.hpp"
#include "scanstation/server/access.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
// 2: garments; 3: sketched garments' outlines; 4: garments' colours; 5: the consent of each scan and
// whether it keeps its frames; 6: each scan's wrapped key, its files sealed
constexpr int kSchemaVersion = 6;
constexpr int kGarmentsSchemaVersion = 2;
constexpr int kColoursSchemaVersion = 4;
constexpr int kConsentSchemaVersion = 5;
constexpr int kKeysSchemaVersion = 6;
constexpr std::string_view kSealedMagic = "SSENC1";
constexpr const char* kDeletedPrefix = "sha256:";

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS scans (
  id TEXT PRIMARY KEY,
  kind TEXT NOT NULL,
  state TEXT NOT NULL,
  stage TEXT NOT NULL DEFAULT '',
  progress REAL NOT NULL DEFAULT 0,
  failure TEXT NOT NULL DEFAULT '',
  created_at_ms INTEGER NOT NULL,
  updated_at_ms INTEGER NOT NULL,
  consent_version TEXT NOT NULL DEFAULT '',
  consent_retention_seconds INTEGER NOT NULL DEFAULT 0,
  consent_at_ms INTEGER NOT NULL DEFAULT 0,
  field_recording_consent INTEGER NOT NULL DEFAULT 0,
  keep_frames INTEGER NOT NULL DEFAULT 0,
  wrapped_key BLOB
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
  Statement& bind(int index, std::span<const std::byte> blob) {
    if (rc_ == SQLITE_OK) rc_ = sqlite3_bind_blob(statement_, index, blob.data(), int(blob.size()), SQLITE_TRANSIENT);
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
    return p ? std::string(reinterpret_cast<const char*>(p), std::size_t(sqlite3_column_bytes(statement_, column)))
             : "";
  }
  std::int64_t integer(int column) const { return sqlite3_column_int64(statement_, column); }
  double real(int column) const { return sqlite3_column_double(statement_, column); }
  bool isNull(int column) const { return sqlite3_column_type(statement_, column) == SQLITE_NULL; }
  std::vector<std::byte> blob(int column) const {
    const auto* p = static_cast<const std::byte*>(sqlite3_column_blob(statement_, column));
    return p ? std::vector<std::byte>(p, p + sqlite3_column_bytes(statement_, column)) : std::vector<std::byte>();
  }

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

constexpr const char* kScanColumns =
    "id, kind, state, stage, progress, failure, created_at_ms, updated_at_ms, consent_version, "
    "consent_retention_seconds, "
    "consent_at_ms, field_recording_consent, keep_frames";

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
  scan.consent = {row.text(8), row.integer(9), row.integer(10), row.integer(11) != 0};
  scan.keepFrames = row.integer(12) != 0;
  return scan;
}

constexpr const char* kGarmentColumns =
    "id, scan_id, pattern, parameters, over, revision, created_at_ms, updated_at_ms, sketch, colour";

GarmentRow garmentFromRow(const Statement& row) {
  return {row.text(0),    row.text(1),    row.text(2),    row.text(3), row.text(4),
          row.integer(5), row.integer(6), row.integer(7), row.text(8), row.text(9)};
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

std::size_t removeEverythingIn(const fs::path& folder) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (fs::remove_all(entry.path(), ec) > 0) ++removed;
  return removed;
}

// Takes away whatever others may do with `path` beyond `mode` (an existing data folder of 0755,
// a database made before its modes were set); returns the mode it had when it was looser.
Result<std::optional<mode_t>> tighten(const fs::path& path, mode_t mode) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    if (errno == ENOENT) return std::optional<mode_t>();
    return fail(ErrorCode::Io, path.string() + ": cannot read its mode: " + std::strerror(errno));
  }
  const mode_t had = info.st_mode & 07777;
  if ((had & ~mode) == 0) return std::optional<mode_t>();
  if (::chmod(path.c_str(), had & mode) != 0)
    return fail(ErrorCode::Io, path.string() + ": cannot make private (mode " + fmt::format("{:o}", had) +
                                   "): " + std::strerror(errno));
  return std::optional<mode_t>(had);
}

// The data folder private (0700), created so or tightened with a warning; scans.db 0600 before
// SQLite opens it, which gives its -wal and -shm the database's own mode.
Status makeDataFolderPrivate(const fs::path& dataFolder) {
  if (Status s = createPrivateDirectories(dataFolder / "scans"); !s) return s;
  auto folder = tighten(dataFolder, 0700);
  if (!folder) return fail(folder.error());
  if (*folder)
    logger("store")->warn("{}: the data folder was open to others (mode {:o}); now 0700", dataFolder.string(),
                          **folder);
  const fs::path database = dataFolder / "scans.db";
  const int fd = ::open(database.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) return fail(ErrorCode::Io, database.string() + ": cannot create: " + std::strerror(errno));
  ::close(fd);
  for (const char* name : {"scans.db", "scans.db-wal", "scans.db-shm"}) {
    auto file = tighten(dataFolder / name, 0600);
    if (!file) return fail(file.error());
    if (*file)
      logger("store")->warn("{}: was open to others (mode {:o}); now 0600", (dataFolder / name).string(), **file);
  }
  return {};
}

// Renamed first, so that a crash half-way through the removal leaves a leftover that the next
// start removes, never a scan folder with some of its files. A leftover of an earlier try goes too.
Status removeFolder(const fs::path& folder) {
  const fs::path doomed = folder.parent_path() / (".deleting-" + folder.filename().string());
  std::error_code ec;
  fs::remove_all(doomed, ec);
  if (ec) return fail(ErrorCode::Io, doomed.string() + ": cannot remove: " + ec.message());
  if (!fs::exists(folder, ec)) return {};
  fs::rename(folder, doomed, ec);
  if (ec) return fail(ErrorCode::Io, folder.string() + ": cannot remove: " + ec.message());
  fs::remove_all(doomed, ec);
  if (ec) return fail(ErrorCode::Io, doomed.string() + ": cannot remove: " + ec.message());
  return syncDirectory(folder.parent_path());
}

std::span<const std::byte> bytesOf(std::string_view text) { return std::as_bytes(std::span(text.data(), text.size())); }

// Whether a file begins as a sealed file does (a file of a store from before encryption does not).
bool isSealed(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string head(kSealedMagic.size(), '\0');
  in.read(head.data(), std::streamsize(head.size()));
  return in.gcount() == std::streamsize(head.size()) && head == kSealedMagic;
}

// The work folder holds scans in plain: only RAM may hold it, and only the daemon's user.
Status checkWorkFolder(const fs::path& folder) {
  struct statfs filesystem {};
  struct stat info {};
  if (::statfs(folder.c_str(), &filesystem) != 0 || ::stat(folder.c_str(), &info) != 0)
    return fail(ErrorCode::Io, folder.string() + ": the work folder cannot be checked: " + std::strerror(errno));
  if (filesystem.f_type != TMPFS_MAGIC && filesystem.f_type != RAMFS_MAGIC)
    return fail(
        ErrorCode::InvalidInput,
        folder.string() + ": the work folder is not on tmpfs or ramfs (file system type " +
            fmt::format("{:#x}", static_cast<unsigned long>(filesystem.f_type)) +
            "), but it holds scans in plain, which must never reach a disk: set [store] work to a folder on tmpfs "
            "(e.g. under /dev/shm), or run under systemd (RuntimeDirectory=)");
  if (info.st_uid != ::geteuid())
    return fail(ErrorCode::InvalidInput, folder.string() + ": the work folder belongs to user " +
                                             std::to_string(info.st_uid) + ", not to the daemon's (" +
                                             std::to_string(::geteuid()) + "): remove it or choose another");
  return {};
}

// This store's own folder below the work root (the root may be shared: /dev/shm), private and in RAM.
Result<fs::path> prepareWorkFolder(const fs::path& root, const fs::path& dataFolder) {
  const fs::path folder =
      root / ("store-" + tokenDigest(fs::absolute(dataFolder).lexically_normal().string()).substr(0, 16));
  if (Status s = createPrivateDirectories(folder); !s) return fail(s.error().context("[store] work"));
  if (auto tightened = tighten(folder, 0700); !tightened) return fail(tightened.error());
  if (Status s = checkWorkFolder(folder); !s) return fail(s.error());
  return folder;
}

// A name beside `target` that recovery takes for a leftover, never for a complete file.
fs::path stagingNameFor(const fs::path& target) {
  thread_local std::mt19937_64 random{std::random_device{}()};
  return target.parent_path() / fmt::format(".{}.sealing-{:016x}", target.filename().string(), random());
}

Status sealFileTo(const SecretKey& key, const std::string& scanId, const fs::path& plain, const fs::path& sealed,
                  const fs::path& relative, bool atomically) {
  auto context = fileContext(scanId, relative);
  if (!context) return fail(context.error());
  auto bytes = readFile(plain);
  if (!bytes) return fail(bytes.error());
  if (atomically) return sealFileAtomically(sealed, key, *context, bytesOf(*bytes));
  auto sealedBytes = seal(key, *context, bytesOf(*bytes));
  if (!sealedBytes) return fail(sealedBytes.error());
  return writeFile(sealed, *sealedBytes);
}

// Each file of the folder `plain` sealed into `sealed` (which exists) under the same names, bound
// to its path `relative` in the scan's folder. Folders are made one at a time, never with their
// parents, so that a scan folder a deletion removed meanwhile is never made again.
Status sealFolderTo(const SecretKey& key, const std::string& scanId, const fs::path& plain, const fs::path& sealed,
                    const fs::path& relative) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(plain, ec)) {
    const fs::path name = entry.path().filename();
    if (entry.is_directory(ec)) {
      if (::mkdir((sealed / name).c_str(), 0700) != 0)
        return fail(ErrorCode::Io, (sealed / name).string() + ": cannot create: " + std::strerror(errno));
      if (Status s = sealFolderTo(key, scanId, entry.path(), sealed / name, relative / name); !s) return s;
    } else if (entry.is_regular_file(ec)) {
      if (Status s = sealFileTo(key, scanId, entry.path(), sealed / name, relative / name, false); !s) return s;
    } else {
      return fail(ErrorCode::InvalidInput, entry.path().string() + ": neither a file nor a folder; not kept");
    }
  }
  if (ec) return fail(ErrorCode::Io, plain.string() + ": cannot list: " + ec.message());
  return {};
}

// The sealed folder `sealed` opened into `plain` (which exists) under the same names.
Status openFolderTo(const SecretKey& key, const std::string& scanId, const fs::path& sealed, const fs::path& plain,
                    const fs::path& relative) {
  std::error_code ec;
  if (!fs::is_directory(sealed, ec))
    return fail(ErrorCode::NotFound, "scan " + scanId + ": no folder " + relative.string());
  for (const auto& entry : fs::directory_iterator(sealed, ec)) {
    const fs::path name = entry.path().filename();
    if (entry.is_directory(ec)) {
      if (::mkdir((plain / name).c_str(), 0700) != 0)
        return fail(ErrorCode::Io, (plain / name).string() + ": cannot create: " + std::strerror(errno));
      if (Status s = openFolderTo(key, scanId, entry.path(), plain / name, relative / name); !s) return s;
      continue;
    }
    auto context = fileContext(scanId, relative / name);
    if (!context) return fail(context.error());
    auto bytes = openFile(entry.path(), key, *context);
    if (!bytes) return fail(bytes.error());
    if (Status s = writeFile(plain / name, *bytes); !s) return s;
  }
  if (ec) return fail(ErrorCode::Io, sealed.string() + ": cannot list: " + ec.message());
  return {};
}

}  // namespace

fs::path defaultWorkRoot() {
  if (const char* runtime = std::getenv("RUNTIME_DIRECTORY"); runtime != nullptr && *runtime != '\0') {
    // systemd lists one folder per RuntimeDirectory= entry, separated by colons: the unit names one.
    const std::string_view all(runtime);
    return fs::path(std::string(all.substr(0, all.find(':'))));
  }
  return fs::path("/dev/shm") / ("scanstation-" + std::to_string(::geteuid()));
}

std::int64_t unixMillisecondsNow() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string deletedScanReference(const std::string& scanId) { return kDeletedPrefix + tokenDigest(scanId); }

Store::Store(fs::path dataFolder, sqlite3* db, SecretKey station, fs::path work)
    : dataFolder_(std::move(dataFolder)), db_(db), station_(std::move(station)), work_(std::move(work)) {}

Store::~Store() {
  sqlite3_close_v2(db_);
  // Nothing of its work outlives the store (a crash's leftovers go at the next open).
  std::error_code ec;
  fs::remove_all(work_, ec);
}

Result<std::unique_ptr<Store>> Store::open(const fs::path& dataFolder, StoreOptions options) {
  if (Status s = makeDataFolderPrivate(dataFolder); !s) return fail(s.error());
  auto work = prepareWorkFolder(options.workRoot, dataFolder);
  if (!work) return fail(work.error());
  const fs::path file = dataFolder / "scans.db";
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr) !=
      SQLITE_OK) {
    std::string message = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close_v2(db);
    return fail(ErrorCode::Io, file.string() + ": cannot open: " + message);
  }
  auto store = std::unique_ptr<Store>(new Store(dataFolder, db, std::move(options.stationKey), std::move(*work)));
  sqlite3_busy_timeout(db, 5000);
  // WAL: readers never wait for the writer; synchronous=FULL: a committed change survives a
  // power cut, which a customer's deletion must.
  for (const char* pragma : {"PRAGMA journal_mode=WAL", "PRAGMA synchronous=FULL", "PRAGMA foreign_keys=ON"})
    if (auto ok = store->execute(pragma); !ok) return fail(ok.error());
  {
    // What is deleted is overwritten with zeros, not left in free pages and cells for anyone who
    // reads the file. Checked, not assumed: a SQLite that ignores it must not hold biometric data.
    Statement secure(db, "PRAGMA secure_delete=ON");
    auto on = secure.step();
    if (!on) return fail(on.error());
    if (!*on || secure.integer(0) != 1)
      return fail(ErrorCode::Unsupported,
                  file.string() + ": this SQLite does not overwrite deleted content (PRAGMA secure_delete)");
  }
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
  if (auto ok = store->migrate(found); !ok) return fail(ok.error().context(file.string()));
  if (auto ok = store->checkStationKey(); !ok) return fail(ok.error());
  if (auto ok = store->recover(); !ok) return fail(ok.error());
  if (auto ok = store->sealPlainFiles(); !ok) return fail(ok.error());
  return store;
}

Status Store::migrate(std::int64_t found) {
  // The schema and any move from an older one in one transaction: a crash half-way leaves the
  // database as it was, never with a column added and its version not moved on.
  if (auto ok = execute("BEGIN IMMEDIATE"); !ok) return ok;
  auto steps = [&]() -> Status {
    if (auto ok = execute(kSchema); !ok) return ok;
    // A garments table made before sketched garments has no outlines: its garments are all
    // pattern ones; one made before colours could be chosen has garments in their patterns' own.
    if (found == kGarmentsSchemaVersion)
      if (auto ok = execute("ALTER TABLE garments ADD COLUMN sketch TEXT NOT NULL DEFAULT ''"); !ok) return ok;
    if (found >= kGarmentsSchemaVersion && found < kColoursSchemaVersion)
      if (auto ok = execute("ALTER TABLE garments ADD COLUMN colour TEXT NOT NULL DEFAULT ''"); !ok) return ok;
    // Scans from before consents were kept: the customer agreed (a scan needed it) when the scan
    // was made, to a text and a retention not recorded; a test scan's consent is the operator's.
    if (found >= 1 && found < kConsentSchemaVersion)
      for (const char* sql : {"ALTER TABLE scans ADD COLUMN consent_version TEXT NOT NULL DEFAULT ''",
                              "ALTER TABLE scans ADD COLUMN consent_retention_seconds INTEGER NOT NULL DEFAULT 0",
                              "ALTER TABLE scans ADD COLUMN consent_at_ms INTEGER NOT NULL DEFAULT 0",
                              "ALTER TABLE scans ADD COLUMN field_recording_consent INTEGER NOT NULL DEFAULT 0",
                              "ALTER TABLE scans ADD COLUMN keep_frames INTEGER NOT NULL DEFAULT 0",
                              "UPDATE scans SET consent_at_ms = created_at_ms, "
                              "consent_version = CASE kind WHEN 'test' THEN 'operator-test' ELSE '' END"})
        if (auto ok = execute(sql); !ok) return ok;
    if (found >= 1 && found < kConsentSchemaVersion)
      if (auto ok = pseudonymiseDeletedScans(); !ok) return ok;
    // Scans from before encryption get a key each; their files are sealed once this commits
    // (sealPlainFiles, which a crash before it finished leaves to the next start).
    if (found >= 1 && found < kKeysSchemaVersion) {
      if (auto ok = execute("ALTER TABLE scans ADD COLUMN wrapped_key BLOB"); !ok) return ok;
      if (auto ok = assignScanKeys(); !ok) return ok;
    }
    return execute("PRAGMA user_version=" + std::to_string(kSchemaVersion));
  };
  if (Status ok = steps(); !ok) {
    (void)execute("ROLLBACK");
    return fail(
        ok.error().context("moving schema " + std::to_string(found) + " on to " + std::to_string(kSchemaVersion)));
  }
  return execute("COMMIT");
}

Status Store::pseudonymiseDeletedScans() {
  // Ids of scans deleted before the audit log stopped naming them; each rewritten on its own,
  // since SQLite has no SHA-256 to do it in one statement.
  std::vector<std::string> gone;
  {
    Statement select(db_,
                     "SELECT DISTINCT scan_id FROM audit WHERE scan_id <> '' AND scan_id NOT LIKE 'sha256:%' "
                     "AND scan_id NOT IN (SELECT id FROM scans)");
    for (;;) {
      auto row = select.step();
      if (!row) return fail(row.error());
      if (!*row) break;
      gone.push_back(select.text(0));
    }
  }
  for (const std::string& id : gone) {
    Statement update(db_, "UPDATE audit SET scan_id = ? WHERE scan_id = ?");
    if (Status ok = update.bind(1, deletedScanReference(id)).bind(2, id).run(); !ok) return ok;
  }
  return {};
}

Status Store::assignScanKeys() {
  std::vector<std::string> ids;
  {
    Statement select(db_, "SELECT id FROM scans WHERE wrapped_key IS NULL");
    for (;;) {
      auto row = select.step();
      if (!row) return fail(row.error());
      if (!*row) break;
      ids.push_back(select.text(0));
    }
  }
  for (const std::string& id : ids) {
    auto key = SecretKey::random();
    if (!key) return fail(key.error());
    auto wrapped = wrapScanKey(station_, *key, id);
    if (!wrapped) return fail(wrapped.error());
    Statement update(db_, "UPDATE scans SET wrapped_key = ? WHERE id = ?");
    if (Status ok = update.bind(1, std::span<const std::byte>(*wrapped)).bind(2, id).run(); !ok) return ok;
  }
  return {};
}

Status Store::checkStationKey() const {
  // One scan's key tells whether this is the station key the store was made with: a clear refusal
  // at start, rather than every file failing to open later.
  std::lock_guard lock(mutex_);
  Statement select(db_, "SELECT id FROM scans WHERE wrapped_key IS NOT NULL LIMIT 1");
  auto row = select.step();
  if (!row) return fail(row.error());
  if (!*row) return {};
  if (auto key = scanKey(select.text(0)); !key)
    return fail(ErrorCode::Corrupt,
                (dataFolder_ / "scans.db").string() +
                    ": the station key does not open the scans' keys; this store was made with another station "
                    "key (credential station-key, or [store] station_key_file): " +
                    key.error().message);
  return {};
}

Result<SecretKey> Store::scanKey(const std::string& id) const {
  Statement select(db_, "SELECT wrapped_key FROM scans WHERE id = ?");
  select.bind(1, id);
  auto row = select.step();
  if (!row) return fail(row.error());
  if (!*row) return fail(ErrorCode::NotFound, "no scan " + id);
  if (select.isNull(0))
    return fail(ErrorCode::Corrupt,
                "scan " + id + ": its key was destroyed (its deletion began): its files cannot be opened");
  return unwrapScanKey(station_, select.blob(0), id);
}

Result<SecretKey> Store::lockedScanKey(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return scanKey(id);
}

Status Store::sealPlainFiles() {
  auto scans = listScans();
  if (!scans) return fail(scans.error());
  for (const ScanRecord& scan : *scans) {
    const fs::path folder = scanFolder(scan.id);
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    auto key = lockedScanKey(scan.id);
    if (!key) return fail(key.error());
    for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (!it->is_regular_file(ec) || isSealed(it->path())) continue;
      // Sealed beside itself, synced and renamed over it: no plaintext of it is left on disk.
      if (Status s = sealFileTo(*key, scan.id, it->path(), it->path(), it->path().lexically_relative(folder), true); !s)
        return fail(s.error().context("sealing a file kept in plain"));
      ++recovery_.sealedPlainFiles;
    }
    if (ec) return fail(ErrorCode::Io, folder.string() + ": cannot list: " + ec.message());
  }
  return {};
}

Status Store::execute(const std::string& sql) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) == SQLITE_OK) return {};
  std::string text = message ? message : sqlite3_errmsg(db_);
  sqlite3_free(message);
  return fail(ErrorCode::Io, "scans.db: " + text);
}

Status Store::recover() {
  // A deletion that destroyed its scan's key before a crash: its files are noise, its rows go too.
  std::vector<std::string> shredded;
  {
    std::lock_guard lock(mutex_);
    Statement select(db_, "SELECT id FROM scans WHERE wrapped_key IS NULL");
    for (;;) {
      auto row = select.step();
      if (!row) return fail(row.error());
      if (!*row) break;
      shredded.push_back(select.text(0));
    }
  }
  for (const std::string& id : shredded) {
    if (auto ok = removeScanFiles(id); !ok) return ok;
    if (auto ok = deleteRows(id); !ok) return ok;
    ++recovery_.removedLeftovers;
  }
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
  // Work in progress of the last run: nothing there was ever part of a scan (its raw frames too).
  recovery_.removedLeftovers += removeEverythingIn(work_);
  // The work folder of a daemon from before encryption, on disk: plaintext to remove.
  std::error_code ec;
  if (fs::remove_all(dataFolder_ / "work", ec) > 0) ++recovery_.removedLeftovers;
  const fs::path root = dataFolder_ / "scans";
  recovery_.removedLeftovers += removeLeftoversIn(root);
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
  // A crash between a deletion and its WAL's truncation leaves deleted bytes there.
  truncateWal();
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

void Store::truncateWal() {
  Statement checkpoint(db_, "PRAGMA wal_checkpoint(TRUNCATE)");
  auto row = checkpoint.step();
  // Busy (1) when a reader holds an old snapshot: then the WAL keeps its bytes until the next try.
  if (!row)
    logger("store")->error("{}: the WAL could not be truncated: {}", dataFolder_.string(), row.error().message);
  else if (*row && checkpoint.integer(0) != 0)
    logger("store")->warn("{}: the WAL could not be truncated now (a reader holds it); it is at the next deletion",
                          dataFolder_.string());
}

Result<TemporaryDirectory> Store::workFolder() const { return TemporaryDirectory::create(work_); }

Result<bool> Store::writable(const std::string& id) const {
  if (deleting_.contains(id)) return false;
  Statement select(db_, "SELECT 1 FROM scans WHERE id = ?");
  select.bind(1, id);
  return select.step();
}

Status Store::placeable(const std::string& id, const fs::path& target) const {
  auto open = writable(id);
  if (!open) return fail(open.error());
  if (!*open)
    return fail(ErrorCode::NotFound,
                "no scan " + id + " (it was deleted): " + target.filename().string() + " not kept");
  std::error_code ec;
  if (fs::exists(target, ec)) return fail(ErrorCode::InvalidState, target.string() + ": already there; not replaced");
  return {};
}

Status Store::refusedIfGone(const std::string& id, const Status& failed) const {
  std::lock_guard lock(mutex_);
  auto open = writable(id);
  if (open && !*open)
    return fail(ErrorCode::NotFound, "no scan " + id + " (it was deleted while its files were sealed)");
  return failed;
}

Status Store::sealInto(const std::string& id, const fs::path& complete, const fs::path& relative,
                       const std::function<Status()>& record) {
  const fs::path target = scanFolder(id) / relative;
  // The key is unwrapped, and the folder to stage in made, only while the scan may be written.
  auto key = [&]() -> Result<SecretKey> {
    std::lock_guard lock(mutex_);
    if (Status s = placeable(id, target); !s) return fail(s.error());
    if (Status s = createPrivateDirectories(target.parent_path()); !s) return fail(s.error());
    return scanKey(id);
  }();
  if (!key) return fail(key.error());
  // Sealed outside the lock (the CPU's work), placed under it.
  auto place = [&](const std::function<Status()>& move) -> Status {
    std::lock_guard lock(mutex_);
    if (Status s = placeable(id, target); !s) return s;
    if (Status s = move(); !s) return s;
    if (Status s = record(); !s) {
      std::error_code ec;
      fs::remove_all(target, ec);  // no row names it
      return s;
    }
    return {};
  };
  std::error_code ec;
  Status placed;
  if (fs::is_directory(complete, ec)) {
    auto staging = StagingDirectory::create(target);
    if (!staging) return refusedIfGone(id, fail(staging.error()));
    if (Status s = sealFolderTo(*key, id, complete, staging->path(), relative); !s) return refusedIfGone(id, s);
    placed = place([&] { return staging->commit(); });
  } else {
    const fs::path staged = stagingNameFor(target);
    if (Status s = sealFileTo(*key, id, complete, staged, relative, true); !s) {
      fs::remove(staged, ec);
      return refusedIfGone(id, s);
    }
    placed = place([&]() -> Status {
      fs::rename(staged, target, ec);
      if (ec)
        return fail(ErrorCode::Io, target.string() + ": cannot move in from " + staged.string() + ": " + ec.message());
      return syncDirectory(target.parent_path());
    });
    fs::remove(staged, ec);  // there only when it was not placed
  }
  if (!placed) return placed;
  // Kept sealed: the plain copy goes now, not when its work folder does.
  fs::remove_all(complete, ec);
  return {};
}

Status Store::moveIntoScan(const std::string& id, const fs::path& complete, const fs::path& relative) {
  return sealInto(id, complete, relative, [] { return Status{}; });
}

Result<std::string> Store::readScanFile(const std::string& id, const fs::path& relative) const {
  auto context = fileContext(id, relative);
  if (!context) return fail(context.error());
  auto key = lockedScanKey(id);
  if (!key) return fail(key.error());
  auto plain = openFile(scanFolder(id) / relative, *key, *context);
  if (!plain) return fail(plain.error());
  return std::string(reinterpret_cast<const char*>(plain->data()), plain->size());
}

Result<TemporaryDirectory> Store::openScanFolder(const std::string& id, const fs::path& relative) const {
  if (auto context = fileContext(id, relative); !context) return fail(context.error());
  auto key = lockedScanKey(id);
  if (!key) return fail(key.error());
  auto work = workFolder();
  if (!work) return fail(work.error());
  if (Status s = openFolderTo(*key, id, scanFolder(id) / relative, work->path(), relative); !s) return fail(s.error());
  return work;
}

fs::path Store::garmentPath(const GarmentRow& garment) {
  return fs::path("garments") / (garment.id + "." + std::to_string(garment.revision));
}

fs::path Store::garmentFolder(const GarmentRow& garment) const {
  return scanFolder(garment.scanId) / garmentPath(garment);
}

Status Store::writeGarmentRow(const GarmentRow& g, bool isNew) {
  if (isNew) {
    Statement insert(db_,
                     "INSERT INTO garments (id, scan_id, pattern, parameters, over, revision, created_at_ms, "
                     "updated_at_ms, sketch, colour) "
                     "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    return insert.bind(1, g.id)
        .bind(2, g.scanId)
        .bind(3, g.pattern)
        .bind(4, g.parameters)
        .bind(5, g.over)
        .bind(6, g.revision)
        .bind(7, g.createdAtMs)
        .bind(8, g.updatedAtMs)
        .bind(9, g.sketch)
        .bind(10, g.colour)
        .run();
  }
  Statement update(db_,
                   "UPDATE garments SET parameters = ?, sketch = ?, colour = ?, revision = ?, updated_at_ms = ? WHERE "
                   "scan_id = ? AND id = ?");
  return update.bind(1, g.parameters)
      .bind(2, g.sketch)
      .bind(3, g.colour)
      .bind(4, g.revision)
      .bind(5, g.updatedAtMs)
      .bind(6, g.scanId)
      .bind(7, g.id)
      .run();
}

Status Store::commitGarment(const GarmentRow& garment, const fs::path& complete,
                            const std::optional<GarmentRow>& replaced) {
  // The row with the folder, under the lock; without its row the folder goes (or the next start removes it).
  if (Status s =
          sealInto(garment.scanId, complete, garmentPath(garment), [&] { return writeGarmentRow(garment, !replaced); });
      !s)
    return s;
  // The revision before is named by no row any more; a crash before this leaves it to the next start.
  if (replaced) (void)removeFolder(garmentFolder(*replaced));
  return {};
}

Status Store::deleteGarment(const std::string& scanId, const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement remove(db_, "DELETE FROM garments WHERE scan_id = ? AND id = ?");
  return remove.bind(1, scanId).bind(2, id).run();
}

Result<std::optional<GarmentRow>> Store::findGarment(const std::string& scanId, const std::string& id) const {
  std::lock_guard lock(mutex_);
  Statement select(db_,
                   (std::string("SELECT ") + kGarmentColumns + " FROM garments WHERE scan_id = ? AND id = ?").c_str());
  select.bind(1, scanId).bind(2, id);
  auto row = select.step();
  if (!row) return fail(row.error());
  if (!*row) return std::optional<GarmentRow>();
  return std::optional<GarmentRow>(garmentFromRow(select));
}

Result<std::vector<GarmentRow>> Store::listGarments(const std::string& scanId) const {
  std::lock_guard lock(mutex_);
  Statement select(
      db_, (std::string("SELECT ") + kGarmentColumns + " FROM garments WHERE scan_id = ? ORDER BY created_at_ms, rowid")
               .c_str());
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
  // The scan's own key, kept only wrapped; the unwrapped one is wiped when this returns.
  auto key = SecretKey::random();
  if (!key) return fail(key.error());
  auto wrapped = wrapScanKey(station_, *key, scan.id);
  if (!wrapped) return fail(wrapped.error());
  std::lock_guard lock(mutex_);
  if (auto ok = execute("BEGIN IMMEDIATE"); !ok) return ok;
  Statement insert(
      db_,
      "INSERT INTO scans (id, kind, created_at_ms, consent_version, consent_retention_seconds, consent_at_ms, "
      "field_recording_consent, keep_frames, state, stage, progress, failure, updated_at_ms, wrapped_key) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.bind(1, scan.id)
      .bind(2, std::string(toString(scan.kind)))
      .bind(3, scan.createdAtMs)
      .bind(4, scan.consent.version)
      .bind(5, scan.consent.retentionSeconds)
      .bind(6, scan.consent.atMs)
      .bind(7, std::int64_t(scan.consent.fieldRecording))
      .bind(8, std::int64_t(scan.keepFrames));
  Status ok = bindProgress(insert, 9, scan).bind(14, std::span<const std::byte>(*wrapped)).run();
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
  Statement update(db_,
                   "UPDATE scans SET state = ?, stage = ?, progress = ?, failure = ?, updated_at_ms = ? WHERE id = ?");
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

Status Store::removeScanFiles(const std::string& id) const { return removeFolder(scanFolder(id)); }

Status Store::deleteRows(const std::string& id) {
  std::lock_guard lock(mutex_);
  if (auto ok = execute("BEGIN IMMEDIATE"); !ok) return ok;
  // The token and the garments' rows go with their scan (ON DELETE CASCADE); the audit keeps
  // that the scan was, not which.
  Statement remove(db_, "DELETE FROM scans WHERE id = ?");
  Status ok = remove.bind(1, id).run();
  if (ok) {
    Statement pseudonymise(db_, "UPDATE audit SET scan_id = ? WHERE scan_id = ?");
    ok = pseudonymise.bind(1, deletedScanReference(id)).bind(2, id).run();
  }
  if (!ok) {
    (void)execute("ROLLBACK");
    return ok;
  }
  if (auto committed = execute("COMMIT"); !committed) return committed;
  truncateWal();
  return {};
}

Status Store::destroyScanKey(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement destroy(db_, "UPDATE scans SET wrapped_key = NULL WHERE id = ?");
  if (Status ok = destroy.bind(1, id).run(); !ok) return ok;
  truncateWal();  // secure_delete overwrote the page; the WAL's older copy of it goes too
  return {};
}

Status Store::deleteScan(const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    auto open = writable(id);
    if (!open) return fail(open.error());
    if (!*open) return fail(ErrorCode::NotFound, "no scan " + id);
    deleting_.insert(id);
  }
  // From here nothing moves into the scan's folder: what is there now is all there will be. The
  // key goes first: from then on its files are noise, wherever a copy of them lies.
  Status removed = destroyScanKey(id);
  if (removed) removed = removeScanFiles(id);
  if (removed) removed = deleteRows(id);
  std::lock_guard lock(mutex_);
  deleting_.erase(id);
  return removed;
}

Status Store::audit(const AuditEntry& entry) {
  std::lock_guard lock(mutex_);
  AuditEntry kept = entry;
  if (!kept.scanId.empty() && !kept.scanId.starts_with(kDeletedPrefix)) {
    // An entry that comes after its scan's deletion began (the deletion's own, or a request's
    // that raced it) never brings the id back into the file.
    auto open = writable(kept.scanId);
    if (!open) return fail(open.error());
    if (!*open) kept.scanId = deletedScanReference(kept.scanId);
  }
  Statement insert(db_, "INSERT INTO audit (at_ms, actor, action, scan_id, detail) VALUES (?, ?, ?, ?, ?)");
  return insert.bind(1, kept.atMs)
      .bind(2, kept.actor)
      .bind(3, kept.action)
      .bind(4, kept.scanId)
      .bind(5, kept.detail)
      .run();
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

Result<std::size_t> Store::pruneAudit(std::chrono::seconds olderThan) {
  std::lock_guard lock(mutex_);
  const std::int64_t cutoff =
      unixMillisecondsNow() - std::chrono::duration_cast<std::chrono::milliseconds>(olderThan).count();
  Statement remove(db_, "DELETE FROM audit WHERE at_ms < ?");
  if (Status ok = remove.bind(1, cutoff).run(); !ok) return fail(ok.error());
  return std::size_t(sqlite3_changes(db_));
}

}  // namespace scanstation::server
