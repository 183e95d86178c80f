#include "scanstation/server/scan_service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "scanstation/body/semantic_body.hpp"
#include "scanstation/body/surface_sections.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/common/logging.hpp"
#include "scanstation/pipeline/capture.hpp"
#include "scanstation/pipeline/processed_scan.hpp"
#include "scanstation/server/access.hpp"
#include "scanstation/server/body_glb.hpp"
#include "scanstation/server/garment_service.hpp"

namespace scanstation::server {
namespace {

// No stage of a scan takes anywhere near this long on the station; one that does is stuck,
// and the watchdog should restart the daemon.
constexpr auto kStageStallLimit = std::chrono::minutes(5);
constexpr std::size_t kIdBytes = 16, kTokenBytes = 32;

bool isFault(RigEventKind kind) {
  return kind != RigEventKind::InterlockClosed && kind != RigEventKind::HeadReconnected;
}

// What a customer's request must say of their consent for it to be kept.
Status checkConsent(const Consent& consent) {
  if (consent.version.empty())
    return fail(ErrorCode::InvalidInput,
                "consent_version: missing: the version of the consent text the customer agreed to");
  if (consent.retentionSeconds <= 0)
    return fail(ErrorCode::InvalidInput,
                "consent retention: missing: how long the customer was told their data is kept");
  if (consent.atMs <= 0) return fail(ErrorCode::InvalidInput, "consent time: missing: when the customer agreed");
  return {};
}

}  // namespace

bool keepsFrames(const ScanRequest& request, bool stationFieldRecordings) {
  if (request.kind == ScanKind::Test) return request.keepFrames;
  return request.consent.fieldRecording && stationFieldRecordings;
}

bool isExpired(const ScanRecord& scan, std::chrono::seconds stationRetention, std::int64_t nowMs) {
  if (scan.kind != ScanKind::Customer) return false;
  std::int64_t retentionMs = std::chrono::duration_cast<std::chrono::milliseconds>(stationRetention).count();
  if (scan.consent.retentionSeconds > 0) retentionMs = std::min(retentionMs, scan.consent.retentionSeconds * 1000);
  return scan.createdAtMs < nowMs - retentionMs;
}

Result<std::unique_ptr<ScanService>> ScanService::create(Store& store, EventBus& events, GarmentService& garments,
                                                         std::unique_ptr<Rig> rig, ScanServiceOptions options) {
  if (auto ok = rig->open(); !ok) return fail(ok.error().context("rig " + options.rigBackend));
  auto heads = rig->heads();
  rig->close();
  if (!heads) return fail(heads.error().context("rig " + options.rigBackend));
  return std::unique_ptr<ScanService>(
      new ScanService(store, events, garments, std::move(rig), std::move(options), std::move(*heads)));
}

ScanService::ScanService(Store& store, EventBus& events, GarmentService& garments, std::unique_ptr<Rig> rig,
                         ScanServiceOptions options, std::vector<HeadInfo> heads)
    : store_(store),
      events_(events),
      garments_(garments),
      rig_(std::move(rig)),
      options_(std::move(options)),
      processor_(rig_->definition()),
      heads_(std::move(heads)) {
  worker_ = std::thread([this] { work(); });
}

ScanService::~ScanService() {
  requestStop();
  if (worker_.joinable()) worker_.join();
}

Result<StartedScan> ScanService::start(const ScanRequest& request, const std::string& actor) {
  StartedScan started;
  started.scan.id = randomHex(kIdBytes);
  started.scan.kind = request.kind;
  started.scan.createdAtMs = started.scan.updatedAtMs = unixMillisecondsNow();
  started.scan.keepFrames = keepsFrames(request, options_.fieldRecordings);
  if (request.kind == ScanKind::Customer) {
    if (Status s = checkConsent(request.consent); !s) return fail(s.error());
    if (request.keepFrames)
      return fail(ErrorCode::InvalidInput,
                  "keep_frames: only an operator's test scan keeps its frames on request; a customer's "
                  "are kept only with the field-recording consent");
    started.scan.consent = request.consent;
  } else {
    started.scan.consent = {std::string(kOperatorTestConsent), 0, started.scan.createdAtMs, false};
  }

  std::lock_guard lock(mutex_);
  if (stopping_) return fail(ErrorCode::InvalidState, "the daemon is stopping and takes no new scans");
  if (current_)
    return fail(ErrorCode::InvalidState,
                "scan " + current_->id + " is " + std::string(toString(current_->state)) + ": one scan at a time");
  std::optional<std::string> digest;
  if (request.kind == ScanKind::Customer) {
    started.token = randomHex(kTokenBytes);
    digest = tokenDigest(started.token);
  }
  if (auto ok = store_.insertScan(started.scan, digest); !ok) return fail(ok.error());
  if (auto ok = store_.audit({started.scan.createdAtMs, actor, "scan-created", started.scan.id,
                              std::string(toString(request.kind)) + ", consent " + started.scan.consent.version});
      !ok)
    return fail(ok.error());
  current_ = started.scan;
  pending_ = true;
  stageStarted_ = std::chrono::steady_clock::now();
  events_.publish("scan", scanToJson(started.scan), started.scan.id);
  events_.publish("station", {{"state", "busy"}});
  wake_.notify_all();
  return started;
}

void ScanService::auditAfterTheFact(const AuditEntry& entry) {
  if (auto ok = store_.audit(entry); !ok)
    logger("daemon")->error("audit: {} of scan {} by {} not recorded: {}", entry.action, entry.scanId, entry.actor,
                            ok.error().message);
}

Status ScanService::removeScan(const ScanRecord& scan, const std::string& actor, const std::string& action) {
  {
    // Checked again at the deletion: only a scan that is not being worked on goes.
    std::lock_guard lock(mutex_);
    if (current_ && current_->id == scan.id)
      return fail(ErrorCode::InvalidState, "scan " + scan.id + " is " + std::string(toString(current_->state)) +
                                               ": it can be deleted once it is ready or failed");
  }
  if (auto ok = store_.deleteScan(scan.id); !ok) return ok;
  garments_.forget(scan.id);
  // The data is gone: what follows only tells of it, and cannot undo the deletion's success.
  auditAfterTheFact({unixMillisecondsNow(), actor, action, scan.id, std::string(toString(scan.kind))});
  events_.publish("scan", {{"id", scan.id}, {"state", "deleted"}, {"by", actor}}, scan.id);
  logger("daemon")->info("scan {} deleted by {}", scan.id, actor);
  return {};
}

Status ScanService::remove(const std::string& id, const std::string& actor) {
  auto scan = store_.findScan(id);
  if (!scan) return fail(scan.error());
  if (!*scan) return fail(ErrorCode::NotFound, "no scan " + id);
  return removeScan(**scan, actor, "scan-deleted");
}

Result<Removal> ScanService::removeEach(const std::function<bool(const ScanRecord&)>& chosen, const std::string& actor,
                                        const std::string& action) {
  std::vector<ScanRecord> doomed;
  {
    // Under the lock, so that the list and the running scan agree; the deletions come after it.
    std::lock_guard lock(mutex_);
    auto scans = store_.listScans();
    if (!scans) return fail(scans.error());
    for (ScanRecord& scan : *scans)
      if (!(current_ && current_->id == scan.id) && chosen(scan)) doomed.push_back(std::move(scan));
  }
  Removal removal;
  for (const ScanRecord& scan : doomed) {
    if (Status s = removeScan(scan, actor, action); !s) {
      ++removal.failed;
      logger("daemon")->error("{}: scan {} could not be deleted: {}", action, scan.id, s.error().message);
      continue;
    }
    ++removal.removed;
  }
  return removal;
}

Result<Removal> ScanService::removeAll(const std::string& actor) {
  return removeEach([](const ScanRecord&) { return true; }, actor, "scan-deleted-in-bulk");
}

Result<Removal> ScanService::removeExpired() {
  const std::int64_t now = unixMillisecondsNow();
  return removeEach([&](const ScanRecord& scan) { return isExpired(scan, options_.retention, now); }, "retention",
                    "scan-expired");
}

StationSnapshot ScanService::snapshot() const {
  std::lock_guard lock(mutex_);
  return {rig_->definition().name,     options_.rigBackend, rig_->interlockOpen(), heads_, current_,
          rig_->definition().schedule, options_.retention};
}

bool ScanService::healthy() const {
  std::lock_guard lock(mutex_);
  return !current_ || std::chrono::steady_clock::now() - stageStarted_ < kStageStallLimit;
}

void ScanService::requestStop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  rig_->abort();  // thread-safe; ends a running capture promptly
  wake_.notify_all();
}

bool ScanService::waitStopped(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return wake_.wait_for(lock, timeout, [&] { return stopped_; });
}

bool ScanService::stopping() const {
  std::lock_guard lock(mutex_);
  return stopping_;
}

void ScanService::work() {
  for (;;) {
    std::unique_lock lock(mutex_);
    wake_.wait(lock, [&] { return pending_ || stopping_; });
    if (!pending_) break;
    pending_ = false;
    ScanRecord scan = *current_;
    lock.unlock();
    runScan(std::move(scan));  // ends with current_ reset
  }
  std::lock_guard lock(mutex_);
  stopped_ = true;
  wake_.notify_all();
}

void ScanService::advance(ScanRecord& scan, ScanState state, const std::string& stage, double progress) {
  const bool newStage = scan.stage != stage || scan.state != state;
  scan.state = state;
  scan.stage = stage;
  scan.progress = progress;
  scan.updatedAtMs = unixMillisecondsNow();
  if (auto ok = store_.updateScan(scan); !ok) logger("daemon")->error("scan {}: {}", scan.id, ok.error().message);
  {
    std::lock_guard lock(mutex_);
    current_ = scan;
    if (newStage) stageStarted_ = std::chrono::steady_clock::now();
  }
  events_.publish(newStage ? "scan" : "progress", scanToJson(scan), scan.id);
}

void ScanService::runScan(ScanRecord scan) {
  Status outcome;
  // The job's boundary: an exception from a library (out of memory, a bug) fails this scan
  // and never reaches the daemon's other threads.
  try {
    outcome = runStages(scan);
  } catch (const std::exception& e) {
    outcome = fail(ErrorCode::Device, std::string("internal error: ") + e.what());
  }
  if (outcome) {
    scan.state = ScanState::Ready;
    scan.progress = 1;
    logger("daemon")->info("scan {} ready", scan.id);
  } else {
    // A failed scan keeps no artefacts: only its row, with the reason, and its token remain.
    if (auto ok = store_.removeScanFiles(scan.id); !ok)
      logger("daemon")->error("scan {}: {}", scan.id, ok.error().message);
    scan.failure = scan.stage.empty() ? outcome.error().message : scan.stage + ": " + outcome.error().message;
    scan.state = ScanState::Failed;
    logger("daemon")->warn("scan {} failed: {}", scan.id, scan.failure);
  }
  scan.updatedAtMs = unixMillisecondsNow();
  if (auto ok = store_.updateScan(scan); !ok) logger("daemon")->error("scan {}: {}", scan.id, ok.error().message);
  {
    // Idle before the final event goes out: a client that acts on it finds the station free.
    std::lock_guard lock(mutex_);
    current_.reset();
  }
  events_.publish("scan", scanToJson(scan), scan.id);
  events_.publish("station", {{"state", "idle"}});
}

Status ScanService::runStages(ScanRecord& scan) {
  // Everything of the capture is made here, outside the scan's folder; what the scan keeps is
  // moved in, and the rest goes with the folder when this returns (or at the next start).
  auto work = store_.workFolder();
  if (!work) return fail(work.error());
  const std::filesystem::path recording = work->path() / "recording";
  auto stopped = [&] { return fail(ErrorCode::Aborted, "stopped: the daemon was shut down"); };
  if (stopping()) return stopped();

  advance(scan, ScanState::Capturing, "capture", 0);
  CaptureOptions capture;
  capture.frameTimeout = options_.frameTimeout;
  capture.createdBy = "scanstationd";
  capture.onGroupDone = [&](std::size_t done, std::size_t groups) {
    advance(scan, ScanState::Capturing, "capture", double(done) / double(groups));
  };
  capture.onEvent = [this](const RigEvent& event) { onRigEvent(event); };
  auto captured = captureRecording(*rig_, recording, capture);
  if (!captured) return fail(stopping() ? stopped().error() : captured.error());
  if (stopping()) return stopped();

  advance(scan, ScanState::Processing, "process", 0);
  auto opened = Recording::open(recording);
  if (!opened) return fail(opened.error());
  auto frames = loadCaptures(*opened);
  if (!frames) return fail(frames.error());
  auto processed = processor_.process(*frames);
  if (!processed) return fail(processed.error());
  frames->clear();  // the frames in memory, too, go as soon as they are not needed
  if (stopping()) return stopped();

  advance(scan, ScanState::Processing, "body", 0);
  auto sections = body::cloudSections(processed->cloud);
  if (!sections) return fail(sections.error());
  auto built = body::buildSemanticBody(**sections, {});
  if (!built) return fail(built.error());
  if (auto ok = body::writeSemanticBody(*built, work->path() / "body"); !ok) return ok;
  if (auto ok = store_.moveIntoScan(scan.id, work->path() / "body", "body"); !ok) return ok;
  // The body is built: the frames are not needed any more.
  if (auto ok = keepFramesIfAsked(scan, recording); !ok) return ok;
  if (stopping()) return stopped();

  advance(scan, ScanState::Processing, "export", 0);
  auto glb = bodyToGlb(built->surface);
  if (!glb) return fail(glb.error());
  if (auto ok = writeFileAtomically(work->path() / "body.glb", *glb); !ok) return ok;
  return store_.moveIntoScan(scan.id, work->path() / "body.glb", "body.glb");
}

Status ScanService::keepFramesIfAsked(const ScanRecord& scan, const std::filesystem::path& recording) {
  if (!scan.keepFrames) {
    std::error_code ec;
    std::filesystem::remove_all(recording, ec);
    if (ec) return fail(ErrorCode::Io, recording.string() + ": the raw frames cannot be deleted: " + ec.message());
    return {};
  }
  // Audited before they are kept: frames that are kept are never kept unaudited.
  const bool test = scan.kind == ScanKind::Test;
  if (auto ok = store_.audit(
          {unixMillisecondsNow(), test ? "operator" : "customer", "frames-kept", scan.id,
           test ? "asked for this test scan" : "field-recording consent, on a station that keeps field recordings"});
      !ok)
    return ok;
  return store_.moveIntoScan(scan.id, recording, "recording");
}

void ScanService::onRigEvent(const RigEvent& event) {
  {
    std::lock_guard lock(mutex_);
    for (HeadInfo& head : heads_)
      if (head.id == event.headId) {
        if (event.kind == RigEventKind::HeadDisconnected) head.connected = false;
        if (event.kind == RigEventKind::HeadReconnected) head.connected = true;
        head.status = event.message.empty() ? std::string(toString(event.kind)) : event.message;
      }
  }
  events_.publish("rig", {{"kind", toString(event.kind)},
                          {"head", event.headId},
                          {"message", event.message},
                          {"fault", isFault(event.kind)}});
  logger("rig")->log(isFault(event.kind) ? spdlog::level::warn : spdlog::level::info, "{}{}{}", toString(event.kind),
                     event.headId.empty() ? "" : " " + event.headId, event.message.empty() ? "" : ": " + event.message);
}

}  // namespace scanstation::server
