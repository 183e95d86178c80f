#include "scanstation/drivers/hardware/hardware_rig.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <numeric>

#include "scanstation/common/logging.hpp"

namespace scanstation {
namespace {

std::shared_ptr<spdlog::logger> log() {
  static const auto logger_ = logger("hardware-rig");
  return logger_;
}

std::string milliseconds(Microseconds us) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f ms", double(us.count()) / 1000.0);
  return text;
}

double meanGrey(const GrayImage& image) {
  if (image.pixels.empty()) return 0;
  return double(std::accumulate(image.pixels.begin(), image.pixels.end(), std::uint64_t{0})) / double(image.pixels.size());
}

// The gain, lit over dark, that the brightest twentieth of the pixels reach.
double brightestGain(const GrayImage& dark, const GrayImage& lit) {
  if (dark.pixels.size() != lit.pixels.size() || lit.pixels.empty()) return 0;
  std::vector<int> gains(lit.pixels.size());
  for (std::size_t i = 0; i < gains.size(); ++i) gains[i] = int(lit.pixels[i]) - int(dark.pixels[i]);
  const auto twentieth = gains.begin() + std::ptrdiff_t(gains.size() * 19 / 20);
  std::nth_element(gains.begin(), twentieth, gains.end());
  return *twentieth;
}

std::size_t patternIndexOf(const PatternSet& set, PatternKind kind) {
  const auto frames = set.frames();
  return std::size_t(std::ranges::find(frames, kind, &PatternFrame::kind) - frames.begin());
}

}  // namespace

// One head's devices. The camera is touched by the controlling thread only, except for
// interrupt() (abort, from any thread): `mutex` guards the pointer. The connection state is
// shared with the controller bus's thread.
struct HardwareRig::HeadSlot {
  const Head* head = nullptr;
  const HeadWiring* wiring = nullptr;
  std::shared_ptr<HeadController> controller;
  std::mutex mutex;
  std::unique_ptr<Camera> camera;
  std::string cameraProblem;
  bool reportedConnected = false;  // what the last event said (under mutex)
  std::uint16_t reportedFaults = 0;
  bool strobeSeen = false;         // since the last trigger
  bool lit = false;                // its projector was last turned on (the controlling thread's)

  // Every request that lights or darkens the projector goes through here, so the safety path
  // knows which projectors to turn off first.
  Status setProjector(int intensityPerMille) {
    auto ok = controller->setProjector(intensityPerMille);
    // A request to light that failed may still have lit it (a reply lost on the way).
    if (intensityPerMille > 0) lit = true;
    else if (ok) lit = false;
    return ok;
  }

  bool connected() {
    std::lock_guard lock(mutex);
    return camera != nullptr && controller != nullptr && controller->connected();
  }
};

std::unique_ptr<HardwareRig> HardwareRig::create(StationWiring wiring, std::shared_ptr<HardwareDevices> devices,
                                                 std::shared_ptr<Clock> clock) {
  return std::unique_ptr<HardwareRig>(new HardwareRig(std::move(wiring), std::move(devices), std::move(clock)));
}

HardwareRig::HardwareRig(StationWiring wiring, std::shared_ptr<HardwareDevices> devices, std::shared_ptr<Clock> clock)
    : Rig(wiring.rig, std::move(clock)), wiring_(std::move(wiring)), devices_(std::move(devices)) {}

HardwareRig::~HardwareRig() { close(); }

HardwareRig::HeadSlot& HardwareRig::slot(std::string_view headId) {
  return **std::ranges::find_if(slots_, [&](const auto& s) { return s->head->id == headId; });
}

std::string HardwareRig::describe(const HeadSlot& slot) const {
  return "head " + slot.head->id + " (controller " + slot.head->serial + ", camera " + slot.wiring->camera + ")";
}

// ---- opening, health and hotplug --------------------------------------------------------

Status HardwareRig::doOpen() {
  auto lines = devices_->openLines(wiring_);
  if (!lines) return fail(lines.error().context("the GPIO board (" + wiring_.lines.chip + ")"));
  lines_ = std::move(*lines);
  auto bus = devices_->openControllerBus();
  if (!bus) return fail(bus.error().context("the head controllers' USB bus"));
  bus_ = std::move(*bus);
  for (const HeadWiring& head : wiring_.heads) {
    auto slot = std::make_unique<HeadSlot>();
    slot->head = wiring_.rig.findHead(head.headId);
    slot->wiring = &head;
    auto controller = bus_->controller(slot->head->serial);
    if (!controller) return fail(controller.error().context(describe(*slot)));
    slot->controller = std::move(*controller);
    slots_.push_back(std::move(slot));
  }
  reopenMissingCameras();
  // The rig is opened for each scan: what changed since the last session is reported, so that
  // whoever shows the heads' state (the daemon's status) sees a head come or go between scans.
  for (auto& s : slots_) {
    s->reportedConnected = s->connected();
    const auto last = lastSession_.find(s->head->id);
    if (last == lastSession_.end() || last->second == s->reportedConnected) continue;
    emit({s->reportedConnected ? RigEventKind::HeadReconnected : RigEventKind::HeadDisconnected, clock().now(), s->head->id,
          describe(*s) + (s->reportedConnected ? ": back" : ": missing")});
  }
  bus_->setHotplugHandler([this](const HeadControllerBus::Arrival& arrival) { onHotplug(arrival); });
  bus_->setStatusHandler([this](const std::string& serial, const ControllerStatus& status) { onStatus(serial, status); });
  if (auto ok = lines_->setLamp(Lamp::Idle); !ok) return fail(ok.error().context("the GPIO board's lamps"));
  auto open = lines_->safetyOpen();
  if (!open) return fail(open.error().context("the GPIO board's safety lines"));
  if (*open) emit({RigEventKind::InterlockOpened, clock().now(), "", "the door interlock or the emergency stop is open"});
  return {};
}

void HardwareRig::reopenMissingCameras() {
  for (auto& s : slots_) {
    {
      std::lock_guard lock(s->mutex);
      if (s->camera != nullptr) continue;
    }
    auto camera = devices_->openCamera(*s->wiring);
    const bool opening = state() == State::Closed;  // asked before the slot's lock: Rig's comes first
    bool reconnected = false;
    {
      std::lock_guard lock(s->mutex);
      if (camera) {
        s->camera = std::move(*camera);
        s->cameraProblem.clear();
      } else {
        s->cameraProblem = camera.error().message;
      }
      // While opening, doOpen reports what changed since the last session.
      reconnected = !opening && camera && !s->reportedConnected && s->controller->connected();
      if (reconnected) s->reportedConnected = true;
    }
    if (reconnected) emit({RigEventKind::HeadReconnected, clock().now(), s->head->id, describe(*s) + ": camera back"});
  }
}

void HardwareRig::onHotplug(const HeadControllerBus::Arrival& arrival) {
  for (auto& s : slots_) {
    if (s->head->serial != arrival.serial) continue;
    const bool connected = s->connected();
    {
      std::lock_guard lock(s->mutex);
      if (connected == s->reportedConnected) return;
      s->reportedConnected = connected;
    }
    emit({connected ? RigEventKind::HeadReconnected : RigEventKind::HeadDisconnected, clock().now(), s->head->id,
          describe(*s) + (arrival.arrived ? ": controller back on the USB bus" : ": controller left the USB bus")});
  }
}

void HardwareRig::onStatus(const std::string& serial, const ControllerStatus& status) {
  for (auto& s : slots_) {
    if (s->head->serial != serial) continue;
    std::uint16_t raised = 0;
    {
      std::lock_guard lock(s->mutex);
      raised = status.faults & ~s->reportedFaults;
      s->reportedFaults = status.faults;
    }
    if (raised == 0) continue;
    std::string names;
    for (const auto& name : faultNames(raised)) names += (names.empty() ? "" : ", ") + name;
    char temperature[32];
    std::snprintf(temperature, sizeof temperature, ", %.1f C", status.temperatureC);
    emit({RigEventKind::HeadFault, clock().now(), s->head->id, describe(*s) + ": " + names + temperature});
  }
}

Result<std::vector<HeadInfo>> HardwareRig::doHeads() {
  reopenMissingCameras();
  (void)watchSafety(Microseconds::zero());  // brings the interlock's state up to date
  std::vector<HeadInfo> heads;
  for (auto& s : slots_) {
    HeadInfo info{s->head->id, s->head->serial, s->connected(), ""};
    if (!s->controller->connected()) {
      info.status = "projector controller " + s->head->serial + " is not on the USB bus";
    } else if (!info.connected) {
      std::lock_guard lock(s->mutex);
      info.status = "camera " + s->wiring->camera + ": " + s->cameraProblem;
    } else if (auto status = s->controller->status(); !status) {
      info.status = status.error().message;
    } else {
      char text[64];
      std::snprintf(text, sizeof text, "%.1f C", status->temperatureC);
      std::string faults;
      for (const auto& name : faultNames(status->faults)) faults += (faults.empty() ? "" : ", ") + name;
      info.status = faults.empty() ? std::string("ok, ") + text : faults + ", " + text;
    }
    heads.push_back(std::move(info));
  }
  return heads;
}

// ---- configuration -----------------------------------------------------------------------

int HardwareRig::exposureOf(const HeadSlot& slot) const {
  const auto it = configuration().exposureUs.find(slot.head->id);
  return it != configuration().exposureUs.end() ? it->second : slot.head->camera.exposureUs;
}

Status HardwareRig::doConfigure(const RigConfiguration& configuration) {
  for (auto& s : slots_) {
    if (!s->connected()) continue;
    auto identity = s->controller->identify();
    if (!identity) return fail(identity.error().context(describe(*s)));
    const CameraModel& projector = s->head->projector.model;
    const int patterns = wiring_.rig.patterns.frameCount();
    if (identity->patternCount < patterns || identity->projectorWidth != projector.width ||
        identity->projectorHeight != projector.height)
      return fail(ErrorCode::Device, describe(*s) + ": the controller holds " + std::to_string(identity->patternCount) +
                                         " patterns for a " + std::to_string(identity->projectorWidth) + "x" +
                                         std::to_string(identity->projectorHeight) + " projector; rig " + wiring_.rig.name +
                                         " needs " + std::to_string(patterns) + " for " + std::to_string(projector.width) +
                                         "x" + std::to_string(projector.height));
    const auto it = configuration.exposureUs.find(s->head->id);
    const int exposure = it != configuration.exposureUs.end() ? it->second : s->head->camera.exposureUs;
    if (auto ok = s->controller->setExposureSync(exposure, wiring_.strobeDelayUs); !ok) return fail(ok.error().context(describe(*s)));
  }
  return {};
}

// ---- safety ------------------------------------------------------------------------------

void HardwareRig::projectorsOff(bool litOnly) {
  for (auto& s : slots_) {
    if ((litOnly && !s->lit) || !s->controller->connected()) continue;
    if (auto ok = s->setProjector(0); !ok)
      log()->error("{}: could not turn the projector off: {}", describe(*s), ok.error().message);
  }
}

Status HardwareRig::watchSafety(Microseconds timeout) {
  auto events = lines_->events(timeout);
  if (!events) return fail(events.error().context("the GPIO board"));
  std::string opened;
  for (const LineEvent& event : *events) {
    switch (event.kind) {
      case LineEvent::Kind::Strobe:
        for (auto& s : slots_)
          if (s->head->id == event.headId) s->strobeSeen = true;
        break;
      case LineEvent::Kind::SafetyOpened: {
        // Only the lit ones, so that the time is theirs; close() tells every one.
        projectorsOff(true);
        opened = event.line + " opened: every lit projector off " + milliseconds(clock().now() - event.timestamp) +
                 " after the edge";
        log()->warn("{}", opened);
        emit({RigEventKind::InterlockOpened, clock().now(), "", opened});
        break;
      }
      case LineEvent::Kind::SafetyClosed:
        emit({RigEventKind::InterlockClosed, clock().now(), "", event.line + " closed"});
        break;
    }
  }
  if (!opened.empty()) return fail(ErrorCode::Interlock, opened + "; capture stopped");
  return {};
}

Status HardwareRig::waitUntil(Microseconds deadline) {
  for (auto now = clock().now(); now < deadline; now = clock().now()) {
    if (abortRequested()) return fail(ErrorCode::Aborted, "capture aborted");
    if (auto ok = watchSafety(std::min(kSafetyPoll, deadline - now)); !ok) return ok;
  }
  return {};
}

// ---- capture -----------------------------------------------------------------------------

Status HardwareRig::startHead(HeadSlot& s) {
  CameraSettings settings;
  settings.width = s.head->camera.model.width;
  settings.height = s.head->camera.model.height;
  settings.exposureUs = exposureOf(s);
  settings.gain = wiring_.cameraGain;
  if (auto ok = s.camera->start(settings); !ok) return fail(ok.error().context(describe(s)));
  if (auto ok = s.controller->setExposureSync(settings.exposureUs, wiring_.strobeDelayUs); !ok)
    return fail(ok.error().context(describe(s)));
  if (auto ok = s.setProjector(wiring_.projectorPerMille); !ok) return fail(ok.error().context(describe(s)));
  return {};
}

Status HardwareRig::stopHeads(const std::vector<HeadSlot*>& slots) {
  Status first;
  for (HeadSlot* s : slots) {
    // One the safety path has already turned off is not held up with a second request.
    if (s->lit && s->controller->connected()) {
      if (auto ok = s->setProjector(0); !ok && first) first = fail(ok.error().context(describe(*s)));
    }
    std::lock_guard lock(s->mutex);
    if (s->camera != nullptr) s->camera->stop();
  }
  return first;
}

Result<CameraFrame> HardwareRig::awaitFrame(HeadSlot& s, Microseconds triggeredAt, Microseconds deadline) {
  for (;;) {
    if (abortRequested()) return fail(ErrorCode::Aborted, "capture aborted");
    if (auto ok = watchSafety(Microseconds::zero()); !ok) return fail(ok.error());
    const auto now = clock().now();
    if (now >= deadline) {
      // The strobe, where wired, tells a camera that never fired from one whose frame was lost.
      std::string why = "no frame within " + milliseconds(deadline - triggeredAt) + " of the trigger";
      if (!s.wiring->strobe.empty())
        why += s.strobeSeen ? " (its strobe " + s.wiring->strobe + " fired: the frame was lost on the way)"
                            : " (no strobe on " + s.wiring->strobe + ": it never exposed; check its trigger cable)";
      emit({RigEventKind::HeadTimeout, now, s.head->id, describe(s) + ": " + why});
      return fail(ErrorCode::Timeout, describe(s) + ": " + why);
    }
    auto frame = s.camera->waitFrame(std::min(kSafetyPoll, deadline - now));
    if (frame) return frame;
    if (frame.error().code == ErrorCode::Timeout) continue;
    if (frame.error().code == ErrorCode::Disconnected) {
      {
        std::lock_guard lock(s.mutex);
        s.cameraProblem = frame.error().message;
        s.camera.reset();
        s.reportedConnected = false;
      }
      emit({RigEventKind::HeadDisconnected, clock().now(), s.head->id, describe(s) + ": camera unplugged"});
    }
    return fail(frame.error().context(describe(s)));
  }
}

Status HardwareRig::captureFrames(const std::vector<HeadSlot*>& slots, std::size_t index, const PatternFrame& pattern,
                                  const FrameSink& deliver) {
  // The lines are looked at before every request too: a request is the longest the loop is
  // away from them.
  for (HeadSlot* s : slots) {
    if (auto ok = watchSafety(Microseconds::zero()); !ok) return ok;
    if (auto ok = s->controller->selectPattern(int(index)); !ok) return fail(ok.error().context(describe(*s)));
  }
  // The cameras take a trigger only once per frame period.
  if (auto ok = waitUntil(nextTrigger_); !ok) return ok;
  if (auto ok = watchSafety(Microseconds::zero()); !ok) return ok;
  for (HeadSlot* s : slots) s->strobeSeen = false;
  if (auto ok = lines_->pulseTrigger(wiring_.triggerPulse); !ok) return fail(ok.error().context("the trigger line"));
  const auto triggered = clock().now();
  double slowestFps = 1e9;
  for (HeadSlot* s : slots) slowestFps = std::min(slowestFps, s->head->camera.fps);
  nextTrigger_ = triggered + Microseconds(std::int64_t(std::ceil(1e6 / slowestFps)));
  const auto deadline = triggered + configuration().frameTimeout;

  std::vector<Frame> frames;
  for (HeadSlot* s : slots) {
    auto frame = awaitFrame(*s, triggered, deadline);
    if (!frame) return fail(frame.error());
    // The driver's timestamp where it is on the rig's clock (CLOCK_MONOTONIC); a driver that
    // stamps on another clock gets the time of arrival instead.
    const auto now = clock().now();
    const auto stamp = frame->timestamp >= scanStart_ && frame->timestamp <= now ? frame->timestamp : now;
    frames.push_back({s->head->id, index, pattern, exposureOf(*s), stamp - scanStart_, std::move(frame->image)});
  }
  for (Frame& frame : frames) {
    if (auto ok = deliver(std::move(frame)); !ok) return ok;
  }
  return {};
}

Status HardwareRig::doCapture(std::size_t group, const std::vector<std::string>& heads, const FrameSink& deliver) {
  std::vector<HeadSlot*> active;
  for (const auto& id : heads) active.push_back(&slot(id));
  if (group == 0) scanStart_ = clock().now();
  auto open = lines_->safetyOpen();
  if (!open) return fail(open.error().context("the GPIO board's safety lines"));
  if (*open) return fail(ErrorCode::Interlock, "the door interlock or the emergency stop is open: close it first");

  const auto captured = [&]() -> Status {
    if (auto ok = watchSafety(Microseconds::zero()); !ok) return ok;
    if (auto ok = lines_->setLamp(Lamp::Capturing); !ok) return fail(ok.error().context("the GPIO board's lamps"));
    for (HeadSlot* s : active) {
      if (auto ok = startHead(*s); !ok) return ok;
    }
    nextTrigger_ = clock().now();
    const auto patterns = wiring_.rig.patterns.frames();
    for (std::size_t k = 0; k < patterns.size(); ++k) {
      if (auto ok = captureFrames(active, k, patterns[k], deliver); !ok) return ok;
    }
    return {};
  }();
  // Whatever happened, no projector stays lit.
  auto stopped = stopHeads(active);
  const bool aborted = !captured && captured.error().code == ErrorCode::Aborted;
  (void)lines_->setLamp(captured && stopped ? Lamp::Idle : aborted ? Lamp::Idle : Lamp::Fault);
  if (!captured) return captured;
  return stopped;
}

void HardwareRig::doAbort() {
  for (auto& s : slots_) {
    std::lock_guard lock(s->mutex);
    if (s->camera != nullptr) s->camera->interrupt();
  }
}

void HardwareRig::doClose() {
  if (bus_ != nullptr) {
    bus_->setHotplugHandler({});
    bus_->setStatusHandler({});
  }
  projectorsOff(false);
  for (auto& s : slots_) {
    std::lock_guard lock(s->mutex);
    if (s->camera != nullptr) s->camera->stop();
  }
  for (auto& s : slots_) lastSession_[s->head->id] = s->reportedConnected;
  slots_.clear();
  bus_.reset();
  if (lines_ != nullptr) (void)lines_->setLamp(Lamp::Idle);
  lines_.reset();
}

// ---- self test ---------------------------------------------------------------------------

Result<CameraFrame> HardwareRig::selfTestFrame(HeadSlot& s, int patternIndex, int intensityPerMille) {
  if (auto ok = s.controller->selectPattern(patternIndex); !ok) return fail(ok.error());
  if (auto ok = s.setProjector(intensityPerMille); !ok) return fail(ok.error());
  if (auto ok = waitUntil(nextTrigger_); !ok) return fail(ok.error());
  if (auto ok = lines_->pulseTrigger(wiring_.triggerPulse); !ok) return fail(ok.error().context("the trigger line"));
  const auto triggered = clock().now();
  nextTrigger_ = triggered + Microseconds(std::int64_t(std::ceil(1e6 / s.head->camera.fps)));
  auto frame = awaitFrame(s, triggered, triggered + configuration().frameTimeout);
  (void)s.setProjector(0);
  return frame;
}

Result<std::vector<HeadSelfTest>> HardwareRig::selfTest() {
  if (state() != State::Open && state() != State::Configured)
    return fail(ErrorCode::InvalidState, "self test: the rig must be open, and not capturing");
  auto open = lines_->safetyOpen();
  if (!open) return fail(open.error().context("the GPIO board's safety lines"));
  if (*open) return fail(ErrorCode::Interlock, "self test: the door interlock or the emergency stop is open: close it first");
  const std::size_t white = patternIndexOf(wiring_.rig.patterns, PatternKind::White);
  const std::size_t black = patternIndexOf(wiring_.rig.patterns, PatternKind::Black);
  std::vector<HeadSelfTest> results;
  nextTrigger_ = clock().now();
  auto heads = doHeads();
  if (!heads) return fail(heads.error());
  for (auto& s : slots_) {
    HeadSelfTest t;
    t.headId = s->head->id;
    const auto problem = [&](const Error& error) { t.problems.push_back(error.message); };
    if (!s->connected()) {
      t.problems.push_back(std::ranges::find(*heads, s->head->id, &HeadInfo::id)->status);
      results.push_back(std::move(t));
      continue;
    }
    if (auto identity = s->controller->identify(); !identity) {
      problem(identity.error());
    } else {
      t.identity = "firmware " + std::to_string(identity->firmwareMajor) + "." + std::to_string(identity->firmwareMinor) + ", " +
                   std::to_string(identity->projectorWidth) + "x" + std::to_string(identity->projectorHeight) + ", " +
                   std::to_string(identity->patternCount) + " patterns";
    }
    if (auto status = s->controller->status(); !status) {
      problem(status.error());
    } else {
      t.temperatureC = status->temperatureC;
      for (const auto& name : faultNames(status->faults)) t.problems.push_back("controller reports: " + name);
    }
    if (auto ok = startHead(*s); !ok) {
      problem(ok.error());
    } else {
      auto dark = selfTestFrame(*s, int(black), 0);
      auto lit = dark ? selfTestFrame(*s, int(white), wiring_.projectorPerMille) : dark;
      if (!dark || !lit) {
        problem(!dark ? dark.error() : lit.error());
      } else {
        t.darkMean = meanGrey(dark->image);
        t.litMean = meanGrey(lit->image);
        t.litGain = brightestGain(dark->image, lit->image);
        if (t.litGain < kSelfTestContrast) {
          char text[200];
          std::snprintf(text, sizeof text,
                        "lit, its brightest pixels gain only %.0f grey levels over dark (at least %.0f): is the projector lit, "
                        "the lens clear, something in view?",
                        t.litGain, kSelfTestContrast);
          t.problems.emplace_back(text);
        }
      }
    }
    (void)stopHeads({s.get()});
    if (auto ok = watchSafety(Microseconds::zero()); !ok) return fail(ok.error());
    t.passed = t.problems.empty();
    results.push_back(std::move(t));
  }
  return results;
}

}  // namespace scanstation
