#pragma once
// The scan session state machine and its one worker: a scan is accepted (consent given, and
// what was agreed to recorded with it), captured from the rig into a recording, processed into
// the body cloud, built into the semantic body and exported as glb, each stage's output made in
// a work folder and moved into the scan's folder by the store, its progress published as events;
// any failure ends the scan as failed, with the reason, and removes its files. One scan at a time.
//
// The least, for the shortest time: the raw frames (the recording) and the cloud never enter the
// scan's folder; they are deleted as soon as the body is built, unless the scan keeps its
// frames (an operator's test scan that asked, or a customer's field-recording consent on a
// station that keeps field recordings: see keepsFrames), which is audited ("frames-kept"). Kept
// frames are in the scan's own folder (recording/), so they go with it.
//
// A deletion is one call (remove, removeAll, removeExpired): the store's files and rows and
// the garments' kept dressing of the scan. Once the scan's data is gone it succeeds, even when
// its audit entry cannot be written (that is logged).
//
// Threads: start, remove, snapshot and the others are called from the HTTP threads and the
// main loop; the rig and the processor are used by the worker thread only. No file is deleted
// under the lock that snapshot and healthy (the watchdog's check) take.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "scanstation/drivers/rig.hpp"
#include "scanstation/fusion/scan_processor.hpp"
#include "scanstation/server/event_bus.hpp"
#include "scanstation/server/store.hpp"

namespace scanstation::server {

class GarmentService;

struct ScanServiceOptions {
  std::string rigBackend;  // for the status: the address it was opened from
  std::chrono::milliseconds frameTimeout{500};
  std::chrono::seconds retention{24 * 3600};
  // Whether this station keeps the raw frames of the customers who gave the separate
  // field-recording consent (rig.field_recordings), as regression data for the simulated rig.
  bool fieldRecordings = false;
};

// What a scan is started with.
struct ScanRequest {
  ScanKind kind = ScanKind::Customer;
  // A customer's: what they agreed to -- the consent text's version, the retention they were
  // shown (the station's at that moment), when, and the field-recording consent. A test scan's
  // is set by start: kOperatorTestConsent, at the start.
  Consent consent;
  bool keepFrames = false;  // an operator's test scan only: keep its raw frames until it is deleted
};

// Whether a scan keeps its raw frames after its body is built: a test scan whose operator asked,
// or a customer scan whose customer gave the field-recording consent on a station that keeps
// field recordings.
bool keepsFrames(const ScanRequest& request, bool stationFieldRecordings);

// Whether a customer scan is past its retention: the station's, or the one its customer was
// shown where that was shorter (they were promised no longer). Test scans never expire.
bool isExpired(const ScanRecord& scan, std::chrono::seconds stationRetention, std::int64_t nowMs);

// What a deletion of many scans did: each scan that could not be deleted is logged and counted,
// and the others are deleted all the same.
struct Removal {
  std::size_t removed = 0;
  std::size_t failed = 0;
};

struct StationSnapshot {
  std::string rigName;
  std::string rigBackend;
  bool interlockOpen = false;
  std::vector<HeadInfo> heads;
  std::optional<ScanRecord> current;  // the scan being worked on
  // The head ids of each group of the capture schedule, in the order they fire: with a capture's
  // progress (groups done / groups), which heads have captured.
  std::vector<std::vector<std::string>> schedule;
  std::chrono::seconds retention{};  // what a customer is told their data is kept for
};

struct StartedScan {
  ScanRecord scan;
  std::string token;  // the customer's token for this scan; empty for an operator's test scan
};

class ScanService {
 public:
  // Reads the rig's heads once (open, heads, close) and starts the worker. `garments` must
  // outlive the service: deletions drop what it keeps of a scan.
  static Result<std::unique_ptr<ScanService>> create(Store& store, EventBus& events, GarmentService& garments,
                                                     std::unique_ptr<Rig> rig, ScanServiceOptions options);
  ~ScanService();
  ScanService(const ScanService&) = delete;
  ScanService& operator=(const ScanService&) = delete;

  // ErrorCode::InvalidState while another scan is being worked on, or while stopping;
  // InvalidInput for a customer scan without its consent's version, retention or time, or one
  // that asks to keep its frames (only the field-recording consent keeps a customer's).
  Result<StartedScan> start(const ScanRequest& request, const std::string& actor);
  // Every file and row of the scan, and the garments' dressing of it; audited. NotFound, or
  // InvalidState for the running scan.
  Status remove(const std::string& id, const std::string& actor);
  // Every scan but the running one.
  Result<Removal> removeAll(const std::string& actor);
  // Customer scans past their retention (isExpired; not the running one).
  Result<Removal> removeExpired();
  StationSnapshot snapshot() const;
  // False when a stage has been running for longer than any stage should (the watchdog's cue).
  bool healthy() const;

  // Takes no more scans, aborts a capture (the scan fails), lets a running stage end (the
  // scan then fails as stopped), and ends the worker. requestStop returns at once.
  void requestStop();
  // Whether the worker ended within `timeout`.
  bool waitStopped(std::chrono::milliseconds timeout);

 private:
  ScanService(Store& store, EventBus& events, GarmentService& garments, std::unique_ptr<Rig> rig,
              ScanServiceOptions options, std::vector<HeadInfo> heads);
  void work();
  void runScan(ScanRecord scan);
  Status runStages(ScanRecord& scan);
  // The recording goes with the work folder, unless the scan keeps its frames (audited first).
  Status keepFramesIfAsked(const ScanRecord& scan, const std::filesystem::path& recording);
  // Records the scan's new state, stage and progress, and publishes it.
  void advance(ScanRecord& scan, ScanState state, const std::string& stage, double progress);
  void onRigEvent(const RigEvent& event);
  // Not the running scan: its files and rows, its dressing, then the audit, event and log.
  Status removeScan(const ScanRecord& scan, const std::string& actor, const std::string& action);
  // Each scan that `chosen` picks (never the running one), taken under the lock, deleted outside it.
  Result<Removal> removeEach(const std::function<bool(const ScanRecord&)>& chosen, const std::string& actor,
                             const std::string& action);
  // An entry the deletion that preceded it does not depend on: a failure is logged, not returned.
  void auditAfterTheFact(const AuditEntry& entry);
  bool stopping() const;

  Store& store_;
  EventBus& events_;
  GarmentService& garments_;
  std::unique_ptr<Rig> rig_;
  ScanServiceOptions options_;
  ScanProcessor processor_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<HeadInfo> heads_;
  std::optional<ScanRecord> current_;  // accepted or being worked on
  bool pending_ = false;               // current_ waits for the worker to begin
  bool stopping_ = false;
  bool stopped_ = false;
  std::chrono::steady_clock::time_point stageStarted_;
  std::thread worker_;
};

}  // namespace scanstation::server
