#pragma once
// The daemon's store, under one data folder: scans.db (SQLite in WAL mode: scans, the
// customers' access tokens, the audit log) and scans/<id>/, each scan's artefacts, every one
// written atomically (a stage's folder appears complete or not at all).
//
// Every file under scans/<id>/ is sealed (docs/encryption-at-rest.md): each scan has a key of its
// own, kept only wrapped by the station key in its row, and each file is bound to its scan and
// its path there. Plaintext exists only in RAM: in memory, and in the work folder, which must be
// on tmpfs or ramfs (checked at open). A deletion destroys the wrapped key first (crypto-shredding).
//
// A scan's garments: a row each (its pattern, parameters, a sketched garment's outline, the
// garment it is worn over, its revision) and their files in scans/<id>/garments/<gid>.<revision>/ (a folder that
// appears whole; a change writes the next revision, then moves the row to it, then removes the old one).
//
// Nothing is written into a scan's folder directly: work in progress (a stage's output, a
// garment's next revision) is made in plain in a work folder (in RAM, outside the data folder),
// sealed by the store into a staging folder inside the scan's folder and moved into place under
// its lock, only while the scan exists and is not being deleted. A deletion marks the scan first, so no write can land
// in its folder once its deletion has begun: a fit that finishes afterwards gets NotFound and its output goes with its
// work folder.
//
// What it keeps is private and leaves nothing behind: the data folder is 0700 (tightened at
// open), files 0600 and folders 0700; SQLite overwrites deleted content (secure_delete) and the
// WAL is truncated after each deletion of a scan, so no byte of a deleted scan stays readable in
// scans.db or scans.db-wal; the audit log keeps only a digest of a deleted scan's id.
//
// At open, whatever a crash interrupted is settled: the work folder is emptied, a deletion that
// had destroyed its key is finished, files left in plain (a store of schema 5) are sealed in
// place, scans still capturing or processing are
// marked failed ("interrupted by a restart") and lose their files, work folders, staging
// leftovers and folders of no scan, and garment folders of no garment's current revision are
// removed. So nothing half-written is ever served. A database of an older schema is moved on
// (PRAGMA user_version).
//
// Threads: every call may come from any thread (one connection, one lock).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <chrono>
#include <set>

#include "scanstation/common/error.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/server/scan_record.hpp"
#include "scanstation/server/scan_vault.hpp"

struct sqlite3;

namespace scanstation::server {

struct AuditEntry {
  std::int64_t atMs = 0;
  std::string actor;   // "customer", "operator", "retention", "daemon"
  std::string action;  // "scan-created", "scan-deleted", ...
  std::string scanId;  // of a scan that is gone: deletedScanReference(its id), never the id itself
  std::string detail;
};

// What the audit log keeps of the id of a scan that is gone: "sha256:" and the SHA-256 of the
// id (lower-case hex). Whoever knows the id (the customer) can show that it was deleted; the
// data folder no longer names it.
std::string deletedScanReference(const std::string& scanId);

struct GarmentRow {
  std::string id;  // 16 lower-case hex digits
  std::string scanId;
  std::string pattern;
  std::string parameters;  // a JSON object, name -> value
  std::string over;        // the garment it is worn over; empty if none
  std::int64_t revision = 1;
  std::int64_t createdAtMs = 0;
  std::int64_t updatedAtMs = 0;
  // A sketched garment's outline as the API shows it (a JSON object: category, tension, curves
  // with their control points, notes); empty for a pattern garment. Its garment.json holds the
  // outline it is fitted from.
  std::string sketch;
  std::string colour;  // "#rrggbb" (sRGB), as the customer chose it; empty: its pattern's own

  bool sketched() const { return !sketch.empty(); }
};

struct RecoveryReport {
  std::size_t interruptedScans = 0;  // marked failed
  std::size_t removedLeftovers = 0;  // work folders, staging folders, temp files, folders of no scan
  std::size_t sealedPlainFiles = 0;  // of a store from before encryption, sealed in place
};

struct StoreOptions {
  SecretKey stationKey;  // wraps every scan's key (the credential station-key)
  // Where plaintext work in progress lives: must be on tmpfs or ramfs. The store keeps its work
  // in a folder of its own below it (one per data folder), and empties that at open.
  std::filesystem::path workRoot;
};

// $RUNTIME_DIRECTORY when systemd set it (RuntimeDirectory=), else /dev/shm/scanstation-<uid>.
std::filesystem::path defaultWorkRoot();

class Store {
 public:
  // Refused (naming the folder) when the work root is not RAM-backed, and when the station key
  // does not open the keys of the scans there (another station's key).
  static Result<std::unique_ptr<Store>> open(const std::filesystem::path& dataFolder, StoreOptions options);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const RecoveryReport& recovery() const { return recovery_; }
  const std::filesystem::path& dataFolder() const { return dataFolder_; }
  std::filesystem::path scanFolder(const std::string& id) const { return dataFolder_ / "scans" / id; }

  // A new scan (with its consent and whether it keeps its frames) and, for a customer scan, the
  // SHA-256 of its token.
  Status insertScan(const ScanRecord& scan, const std::optional<std::string>& tokenHash);
  // Its state, stage, progress, failure and updated_at_ms.
  Status updateScan(const ScanRecord& scan);
  Result<std::optional<ScanRecord>> findScan(const std::string& id) const;
  Result<std::vector<ScanRecord>> listScans() const;  // newest first
  // The scan that a customer token (its SHA-256) opens, if any.
  Result<std::optional<std::string>> scanOfToken(const std::string& tokenHash) const;

  // A private folder for work in progress in the store's work folder (RAM), removed when it goes.
  Result<TemporaryDirectory> workFolder() const;
  // This store's own folder below the work root, where workFolder() makes its folders.
  const std::filesystem::path& workPath() const { return work_; }
  // Seals `complete` (a whole file or folder in a work folder) into scans/<id>/<relative>: every
  // file, recursively under the same names, sealed with the scan's key and the context of its
  // final path, first into a staging name inside the scan's folder, then moved into place and
  // synced. NotFound while the scan has no row or is being deleted, InvalidState when something
  // is there already: then nothing of it is kept in the scan's folder.
  Status moveIntoScan(const std::string& id, const std::filesystem::path& complete,
                      const std::filesystem::path& relative);
  // The plain bytes of the scan's file `relative`; Corrupt when it does not open (altered, moved
  // from another scan or name, its key destroyed), NotFound when it is not there.
  Result<std::string> readScanFile(const std::string& id, const std::filesystem::path& relative) const;
  // The scan's folder `relative` opened into a work folder (same names), for readers of folders.
  Result<TemporaryDirectory> openScanFolder(const std::string& id, const std::filesystem::path& relative) const;

  // The scan gone whole. It is marked as being deleted first (from then on nothing moves into
  // its folder), then its wrapped key is destroyed (and the WAL truncated: its files are noise
  // from then on), then its folder goes, then its rows (the scan, its token, its garments) in one
  // transaction that also rewrites its audit entries to deletedScanReference(id); then the WAL is
  // truncated. NotFound when there is no such scan, or it is being deleted already.
  Status deleteScan(const std::string& id);
  // Every file of the scan, its row kept (a failed scan keeps only its reason).
  Status removeScanFiles(const std::string& id) const;

  // The folder of a garment's files at one revision, and that path relative to its scan's folder.
  std::filesystem::path garmentFolder(const GarmentRow& garment) const;
  static std::filesystem::path garmentPath(const GarmentRow& garment);
  // A garment's revision, whole: `complete` (its committed staging folder, see moveIntoScan)
  // moved to garmentFolder(garment) and its row written -- inserted when `replaced` is empty,
  // else updated (parameters, sketch, colour, revision, updated_at_ms) -- together, and only
  // while its scan exists and is not being deleted (NotFound otherwise). Then the folder of
  // `replaced`, the revision before, is removed.
  Status commitGarment(const GarmentRow& garment, const std::filesystem::path& complete,
                       const std::optional<GarmentRow>& replaced);
  Status deleteGarment(const std::string& scanId, const std::string& id);
  Result<std::optional<GarmentRow>> findGarment(const std::string& scanId, const std::string& id) const;
  Result<std::vector<GarmentRow>> listGarments(const std::string& scanId) const;  // oldest first

  // An entry of a scan that is gone (deleted, or being deleted) is kept with
  // deletedScanReference(its id) in place of the id.
  Status audit(const AuditEntry& entry);
  Result<std::vector<AuditEntry>> auditLog() const;  // oldest first
  // Removes the entries older than `olderThan`; returns how many.
  Result<std::size_t> pruneAudit(std::chrono::seconds olderThan);

 private:
  Store(std::filesystem::path dataFolder, sqlite3* db, SecretKey station, std::filesystem::path work);
  Status execute(const std::string& sql) const;
  Status migrate(std::int64_t found);
  Status pseudonymiseDeletedScans();  // in the audit log of a schema before 5
  Status assignScanKeys();            // to the scans of a schema before 6
  Status checkStationKey() const;
  Status recover();
  Status sealPlainFiles();  // left by a schema before 6
  // The scan's key, unwrapped for the time it is used; NotFound without a row, Corrupt without a key.
  Result<SecretKey> scanKey(const std::string& id) const;  // the lock must be held
  Result<SecretKey> lockedScanKey(const std::string& id) const;
  Status removeStaleGarmentFolders(const std::string& scanId);
  // Whether the scan has a row and is not being deleted; the lock must be held.
  Result<bool> writable(const std::string& id) const;
  // Whether something may be placed at `target` in the scan's folder now: NotFound, InvalidState;
  // the lock must be held.
  Status placeable(const std::string& id, const std::filesystem::path& target) const;
  // `failed`, or NotFound when the scan's deletion began meanwhile (and removed what was staged).
  Status refusedIfGone(const std::string& id, const Status& failed) const;
  // moveIntoScan; `record` runs under the lock once it is in place (a garment's row), and when it
  // fails what was placed goes again.
  Status sealInto(const std::string& id, const std::filesystem::path& complete, const std::filesystem::path& relative,
                  const std::function<Status()>& record);
  Status destroyScanKey(const std::string& id);
  Status writeGarmentRow(const GarmentRow& garment, bool isNew);  // the lock must be held
  Status deleteRows(const std::string& id);
  // Truncates the WAL, so that nothing deleted stays readable in it; a failure is logged.
  void truncateWal();

  std::filesystem::path dataFolder_;
  sqlite3* db_;
  SecretKey station_;
  std::filesystem::path work_;  // this store's own folder below the work root
  mutable std::mutex mutex_;
  std::set<std::string> deleting_;  // scans whose deletion has begun; under mutex_
  RecoveryReport recovery_;
};

std::int64_t unixMillisecondsNow();

}  // namespace scanstation::server
