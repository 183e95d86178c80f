#pragma once
// The daemon's store, under one data folder: scans.db (SQLite in WAL mode: scans, the
// customers' access tokens, the audit log) and scans/<id>/, each scan's artefacts, every one
// written atomically (a stage's folder appears complete or not at all).
//
// A scan's garments: a row each (its pattern, parameters, a sketched garment's outline, the
// garment it is worn over, its revision) and their files in scans/<id>/garments/<gid>.<revision>/ (a folder that appears
// whole; a change writes the next revision, then moves the row to it, then removes the old one).
//
// At open, whatever a crash interrupted is settled: scans still capturing or processing are
// marked failed ("interrupted by a restart") and lose their files, staging leftovers and
// folders of no scan, and garment folders of no garment's current revision are removed. So nothing half-written is ever served.
//
// Threads: every call may come from any thread (one connection, one lock).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/server/scan_record.hpp"

struct sqlite3;

namespace scanstation::server {

struct AuditEntry {
  std::int64_t atMs = 0;
  std::string actor;   // "customer", "operator", "retention", "daemon"
  std::string action;  // "scan-created", "scan-deleted", ...
  std::string scanId;
  std::string detail;
};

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
  std::size_t removedLeftovers = 0;  // staging folders, temp files, folders of no scan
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

  // A new scan and, for a customer scan, the SHA-256 of its token.
  Status insertScan(const ScanRecord& scan, const std::optional<std::string>& tokenHash);
  Status updateScan(const ScanRecord& scan);
  Result<std::optional<ScanRecord>> findScan(const std::string& id) const;
  Result<std::vector<ScanRecord>> listScans() const;  // newest first
  // The scan that a customer token (its SHA-256) opens, if any.
  Result<std::optional<std::string>> scanOfToken(const std::string& tokenHash) const;
  // Every file of the scan, then its rows (the scan and its token).
  Status deleteScan(const std::string& id);
  // Every file of the scan, its row kept (a failed scan keeps only its reason).
  Status removeScanFiles(const std::string& id) const;
  // The folder of a garment's files at one revision.
  std::filesystem::path garmentFolder(const GarmentRow& garment) const;
  Status insertGarment(const GarmentRow& garment);
  // Its parameters, sketch, revision and updated_at_ms.
  Status updateGarment(const GarmentRow& garment);
  Status deleteGarment(const std::string& scanId, const std::string& id);
  Result<std::optional<GarmentRow>> findGarment(const std::string& scanId, const std::string& id) const;
  Result<std::vector<GarmentRow>> listGarments(const std::string& scanId) const;  // oldest first
  Status audit(const AuditEntry& entry);
  Result<std::vector<AuditEntry>> auditLog() const;  // oldest first

 private:
  Store(std::filesystem::path dataFolder, sqlite3* db);
  Status execute(const std::string& sql) const;
  Status recover();
  Status removeStaleGarmentFolders(const std::string& scanId);

  std::filesystem::path dataFolder_;
  sqlite3* db_;
  mutable std::mutex mutex_;
  RecoveryReport recovery_;
};

std::int64_t unixMillisecondsNow();

}  // namespace scanstation::server
