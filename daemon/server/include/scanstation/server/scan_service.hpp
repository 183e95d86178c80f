#pragma once
// The scan session state machine and its one worker: a scan is accepted (consent given),
// captured from the rig into a recording, processed into the body cloud, built into the
// semantic body and exported as glb, each stage's output written atomically into the scan's
// folder and its progress published as events; any failure ends the scan as failed, with the
// reason, and removes its files. One scan at a time.
//
// Threads: start, remove, snapshot and the others are called from the HTTP threads and the
// main loop; the rig and the processor are used by the worker thread only.

#include <chrono>
#include <condition_variable>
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

struct ScanServiceOptions {
  std::string rigBackend;  // for the status: the address it was opened from
  std::chrono::milliseconds frameTimeout{500};
  std::chrono::seconds retention{24 * 3600};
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
  // Reads the rig's heads once (open, heads, close) and starts the worker.
  static Result<std::unique_ptr<ScanService>> create(Store& store, EventBus& events, std::unique_ptr<Rig> rig,
                                                     ScanServiceOptions options);
  ~ScanService();
  ScanService(const ScanService&) = delete;
  ScanService& operator=(const ScanService&) = delete;

  // ErrorCode::InvalidState while another scan is being worked on, or while stopping.
  Result<StartedScan> start(ScanKind kind, const std::string& actor);
  // Every file and row of the scan; audited. NotFound, or InvalidState for the running scan.
  Status remove(const std::string& id, const std::string& actor);
  // Every scan but the running one; returns how many were removed.
  Result<std::size_t> removeAll(const std::string& actor);
  // Customer scans older than the retention period (not the running one).
  Result<std::size_t> removeExpired();
  StationSnapshot snapshot() const;
  // False when a stage has been running for longer than any stage should (the watchdog's cue).
  bool healthy() const;

  // Takes no more scans, aborts a capture (the scan fails), lets a running stage end (the
  // scan then fails as stopped), and ends the worker. requestStop returns at once.
  void requestStop();
  // Whether the worker ended within `timeout`.
  bool waitStopped(std::chrono::milliseconds timeout);

 private:
  ScanService(Store& store, EventBus& events, std::unique_ptr<Rig> rig, ScanServiceOptions options,
              std::vector<HeadInfo> heads);
  void work();
  void runScan(ScanRecord scan);
  Status runStages(ScanRecord& scan);
  // Records the scan's new state, stage and progress, and publishes it.
  void advance(ScanRecord& scan, ScanState state, const std::string& stage, double progress);
  void onRigEvent(const RigEvent& event);
  Status removeScan(const ScanRecord& scan, const std::string& actor, const std::string& action);
  bool stopping() const;

  Store& store_;
  EventBus& events_;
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
