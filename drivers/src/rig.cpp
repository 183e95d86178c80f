#include "scanstation/drivers/rig.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "scanstation/common/logging.hpp"

namespace scanstation {
namespace {

std::shared_ptr<spdlog::logger> log() {
  static const auto logger_ = logger("rig");
  return logger_;
}

double milliseconds(Microseconds us) { return double(us.count()) / 1000.0; }

}  // namespace

std::string_view toString(Rig::State state) {
  switch (state) {
    case Rig::State::Closed: return "closed";
    case Rig::State::Open: return "open";
    case Rig::State::Configured: return "configured";
    case Rig::State::Capturing: return "capturing";
  }
  return "unknown";
}

Rig::Rig(RigDefinition definition, std::shared_ptr<Clock> clock)
    : definition_(std::move(definition)), patterns_(definition_.patterns.frames()), clock_(std::move(clock)) {}

Rig::~Rig() = default;

Rig::State Rig::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

void Rig::setEventHandler(std::function<void(const RigEvent&)> handler) {
  std::lock_guard lock(mutex_);
  eventHandler_ = std::move(handler);
}

Status Rig::checkState(std::string_view operation, std::initializer_list<State> allowed) const {
  if (std::ranges::find(allowed, state_) != allowed.end()) return {};
  return fail(ErrorCode::InvalidState,
              "rig " + definition_.name + ": cannot " + std::string(operation) + " while " + std::string(toString(state_)));
}

Status Rig::open() {
  {
    std::lock_guard lock(mutex_);
    if (auto ok = checkState("open", {State::Closed}); !ok) return ok;
  }
  const auto start = clock_->now();
  interlockOpen_ = false;  // a backend that finds the interlock open reports it as an event
  if (auto ok = doOpen(); !ok) {
    log()->error("open failed: {}", ok.error().message);
    return ok;
  }
  auto heads = doHeads();
  if (!heads) {
    doClose();
    return fail(heads.error());
  }
  std::lock_guard lock(mutex_);
  disconnected_.clear();
  for (const auto& head : *heads) {
    if (!head.connected) disconnected_.insert(head.id);
  }
  state_ = State::Open;
  log()->info("rig {} open: {} of {} heads connected ({:.1f} ms)", definition_.name, heads->size() - disconnected_.size(),
              definition_.heads.size(), milliseconds(clock_->now() - start));
  return {};
}

Result<std::vector<HeadInfo>> Rig::heads() {
  {
    std::lock_guard lock(mutex_);
    if (auto ok = checkState("list heads", {State::Open, State::Configured}); !ok) return fail(ok.error());
  }
  return doHeads();
}

Status Rig::configure(const RigConfiguration& configuration) {
  std::lock_guard lock(mutex_);
  if (auto ok = checkState("configure", {State::Open, State::Configured}); !ok) return ok;
  for (const auto& [id, exposure] : configuration.exposureUs) {
    const Head* head = definition_.findHead(id);
    if (head == nullptr) return fail(ErrorCode::InvalidInput, "configure: no head '" + id + "' in rig " + definition_.name);
    if (exposure <= 0 || exposure > 1e6 / head->camera.fps)
      return fail(ErrorCode::InvalidInput, "configure: head " + id + ": exposure " + std::to_string(exposure) +
                                               " us does not fit its frame period");
  }
  if (configuration.frameTimeout <= Microseconds::zero())
    return fail(ErrorCode::InvalidInput, "configure: the frame timeout must be positive");
  if (auto ok = doConfigure(configuration); !ok) return ok;
  configuration_ = configuration;
  state_ = State::Configured;
  return {};
}

Status Rig::checkFrame(const Frame& frame, std::map<std::string, std::size_t>& nextIndex) const {
  const auto it = nextIndex.find(frame.headId);
  if (it == nextIndex.end())
    return fail(ErrorCode::Device, "head '" + frame.headId + "' delivered a frame but is not capturing in this group");
  const Head& head = *definition_.findHead(frame.headId);
  const std::string where = "head " + head.id + " frame " + std::to_string(frame.index);
  if (frame.index != it->second || frame.index >= patterns_.size() || frame.pattern != patterns_[frame.index])
    return fail(ErrorCode::Device, where + ": out of order (expected frame " + std::to_string(it->second) + ")");
  const auto expected = std::size_t(head.camera.model.width) * head.camera.model.height;
  if (frame.image.width != head.camera.model.width || frame.image.height != head.camera.model.height ||
      frame.image.pixels.size() != expected)
    return fail(ErrorCode::Corrupt, where + " (" + frame.pattern.name() + "): corrupt frame: " +
                                        std::to_string(frame.image.pixels.size()) + " bytes, expected " +
                                        std::to_string(head.camera.model.width) + "x" +
                                        std::to_string(head.camera.model.height) + " = " + std::to_string(expected));
  ++it->second;
  return {};
}

Result<CaptureReport> Rig::capture(std::size_t group, const FrameSink& sink) {
  CaptureReport report;
  report.group = group;
  {
    std::lock_guard lock(mutex_);
    if (auto ok = checkState("capture", {State::Configured}); !ok) return fail(ok.error());
    if (group >= definition_.schedule.size())
      return fail(ErrorCode::InvalidInput, "capture: group " + std::to_string(group) + " is not in the schedule (" +
                                               std::to_string(definition_.schedule.size()) + " groups)");
    if (interlockOpen_) return fail(ErrorCode::Interlock, "capture: the booth's interlock is open; close the door first");
    for (const auto& id : definition_.schedule[group])
      (disconnected_.contains(id) ? report.headsMissing : report.headsCaptured).push_back(id);
    state_ = State::Capturing;
    abortRequested_ = false;
  }
  const auto start = clock_->now();
  std::map<std::string, std::size_t> nextIndex;
  for (const auto& id : report.headsCaptured) nextIndex[id] = 0;

  const FrameSink checked = [&](Frame&& frame) -> Status {
    if (abortRequested_) return fail(ErrorCode::Aborted, "capture aborted");
    if (auto ok = checkFrame(frame, nextIndex); !ok) {
      if (ok.error().code == ErrorCode::Corrupt)
        emit({RigEventKind::FrameCorrupt, clock_->now(), frame.headId, ok.error().message});
      return ok;
    }
    ++report.frames;
    return sink(std::move(frame));
  };
  Status status = report.headsCaptured.empty() ? Status{} : doCapture(group, report.headsCaptured, checked);
  if (status) {
    const std::size_t frameCount = patterns_.size();
    for (const auto& [id, delivered] : nextIndex) {
      if (delivered != frameCount) {
        status = fail(ErrorCode::Device, "head " + id + " delivered " + std::to_string(delivered) + " of " +
                                             std::to_string(frameCount) + " frames");
        break;
      }
    }
  }
  if (abortRequested_) {
    emit({RigEventKind::CaptureAborted, clock_->now(), "", "capture of group " + std::to_string(group) + " aborted"});
    status = fail(ErrorCode::Aborted, "capture of group " + std::to_string(group) + " aborted");
  }
  report.duration = clock_->now() - start;
  {
    std::lock_guard lock(mutex_);
    if (state_ == State::Capturing) state_ = State::Configured;
  }
  if (!status) {
    log()->warn("capture of group {} failed after {} frames: {}", group, report.frames, status.error().message);
    return fail(status.error());
  }
  log()->info("captured group {}: {} heads, {} frames in {:.1f} ms", group, report.headsCaptured.size(), report.frames,
              milliseconds(report.duration));
  return report;
}

void Rig::abort() {
  abortRequested_ = true;
  doAbort();
}

void Rig::close() {
  std::lock_guard lock(mutex_);
  if (state_ == State::Closed) return;
  doClose();
  state_ = State::Closed;
}

void Rig::emit(RigEvent event) {
  std::function<void(const RigEvent&)> handler;
  {
    std::lock_guard lock(mutex_);
    switch (event.kind) {
      case RigEventKind::HeadDisconnected: disconnected_.insert(event.headId); break;
      case RigEventKind::HeadReconnected: disconnected_.erase(event.headId); break;
      case RigEventKind::InterlockOpened: interlockOpen_ = true; break;
      case RigEventKind::InterlockClosed: interlockOpen_ = false; break;
      default: break;
    }
    handler = eventHandler_;
  }
  log()->warn("{}{}{}: {}", toString(event.kind), event.headId.empty() ? "" : " ", event.headId, event.message);
  if (handler) handler(event);
}

}  // namespace scanstation
