#pragma once
// The daemon's store, under one data folder: scans.db (SQLite in WAL mode: scans, the
// customers' access tokens, the audit log) and scans/<id>/, each scan's artefacts, every one
// written atomically (a stage's folder appears complete or not at all).
//
// A scan's garments: a row each (its pattern, parameters, a sketched garment's outline, the
// garment it is worn over, its revision) and their files in scans/<id>/garments/<gid>.<revision>/ (a folder that appears
// whole; a change writes the next revision, then moves the row to it, then removes the old one).
//
// Nothing is written into a scan's folder directly: work in progress (a stage's output, a
// garment's next revision) is made in a work folder (DATA/work/, outside every scan's folder)
// and moved in by the store, under its lock, only while the scan exists and is not being
// deleted. A deletion marks the scan first, so no write can land in its folder once its
// deletion has begun: a fit that finishes afterwards gets NotFound and its output goes with its
// work folder.
//
// What it keeps is private and leaves nothing behind: the data folder is 0700 (tightened at
// open), files 0600 and folders 0700; SQLite overwrites deleted content (secure_delete) and the
// WAL is truncated after each deletion of a scan, so no byte of a deleted scan stays readable in
// scans.db or scans.db-wal; the audit log keeps only a digest of a deleted scan's id.
//
// At open, whatever a crash interrupted is settled: scans still capturing or processing are
// marked failed ("interrupted by a restart") and lose their files, work folders, staging
// leftovers and folders of no scan, and garment folders of no garment's current revision are
// removed. So nothing half-written is ever served. A database of an older schema is moved on
// (PRAGMA user_version).
//
// Threads: every call may come from any thread (one connection, one lock).

#include <cstdint>
#include <filesystem>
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
  std::string id;      // 16 lower-case hex digits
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
};

class Store {
 public:
  static Result<std::unique_ptr<Store>> open(const std::filesystem::path& dataFolder);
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

  // A private folder for work in progress under DATA/work/, removed when it goes.
  Result<TemporaryDirectory> workFolder() const;
  // Moves `complete` (a file or folder on the data folder's file system, already on disk: a
  // committed StagingDirectory, a file written atomically) to scans/<id>/<relative>, and syncs
  // the folder it lands in. NotFound while the scan has no row or is being deleted, InvalidState
  // when something is there already: then `complete` stays where it was.
  Status moveIntoScan(const std::string& id, const std::filesystem::path& complete, const std::filesystem::path& relative);

  // The scan gone whole. It is marked as being deleted first (from then on nothing moves into
  // its folder), then its folder goes, then its rows (the scan, its token, its garments) in one
  // transaction that also rewrites its audit entries to deletedScanReference(id); then the WAL is
  // truncated. NotFound when there is no such scan, or it is being deleted already.
  Status deleteScan(const std::string& id);
  // Every file of the scan, its row kept (a failed scan keeps only its reason).
  Status removeScanFiles(const std::string& id) const;

  // The folder of a garment's files at one revision.
  std::filesystem::path garmentFolder(const GarmentRow& garment) const;
  // A garment's revision, whole: `complete` (its committed staging folder, see moveIntoScan)
  // moved to garmentFolder(garment) and its row written -- inserted when `replaced` is empty,
  // else updated (parameters, sketch, colour, revision, updated_at_ms) -- together, and only
  // while its scan exists and is not being deleted (NotFound otherwise). Then the folder of
  // `replaced`, the revision before, is removed.
  Status commitGarment(const GarmentRow& garment, const std::filesystem::path& complete, const std::optional<GarmentRow>& replaced);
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
  Store(std::filesystem::path dataFolder, sqlite3* db);
  Status execute(const std::string& sql) const;
  Status migrate(std::int64_t found);
  Status pseudonymiseDeletedScans();  // in the audit log of a schema before 5
  Status recover();
  Status removeStaleGarmentFolders(const std::string& scanId);
  // Whether the scan has a row and is not being deleted; the lock must be held.
  Result<bool> writable(const std::string& id) const;
  // Moves `complete` to `target` in a writable scan's folder; the lock must be held.
  Status moveInto(const std::string& id, const std::filesystem::path& complete, const std::filesystem::path& target);
  Status writeGarmentRow(const GarmentRow& garment, bool isNew);  // the lock must be held
  Status deleteRows(const std::string& id);
  // Truncates the WAL, so that nothing deleted stays readable in it; a failure is logged.
  void truncateWal();

  std::filesystem::path dataFolder_;
  sqlite3* db_;
  mutable std::mutex mutex_;
  std::set<std::string> deleting_;  // scans whose deletion has begun; under mutex_
  RecoveryReport recovery_;
};

std::int64_t unixMillisecondsNow();

}  // namespace scanstation::server
