#include "scanstation/drivers/hardware/hardware_rig.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

std::string celsius(double temperature) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f C", temperature);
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

bool endsTheRun(const Error& error) { return error.code == ErrorCode::Interlock || error.code == ErrorCode::Aborted; }

}  // namespace

// One head's devices and what the rig last said of it; the controlling thread's alone.
struct HardwareRig::HeadSlot {
  const Head* head = nullptr;
  const HeadWiring* wiring = nullptr;
  std::shared_ptr<HeadController> controller;
  std::unique_ptr<Camera> camera;
  std::string cameraProblem;
  bool reportedConnected = false;
  std::uint16_t reportedFaults = 0;
  bool strobeSeen = false;                    // since the last trigger
  bool lit = false;                           // its projector was last turned on
  std::optional<std::uint32_t> lastSequence;  // the camera's last frame in this stream

  bool connected() const { return camera != nullptr && controller->connected(); }

  // Every request that lights or darkens the projector goes through here, so that the safety
  // path knows which projectors to turn off first.
  Status setProjector(int intensityPerMille) {
    auto ok = controller->setProjector(intensityPerMille);
    // A request to light that failed may still have lit it (a reply lost on the way).
    if (intensityPerMille > 0) lit = true;
    else if (ok) lit = false;
    return ok;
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

HardwareRig::HeadSlot* HardwareRig::slotOfSerial(const std::string& serial) {
  const auto it = std::ranges::find_if(slots_, [&](const auto& s) { return s->head->serial == serial; });
  return it == slots_.end() ? nullptr : it->get();
}

std::string HardwareRig::describe(const HeadSlot& slot) const {
  return "head " + slot.head->id + " (controller " + slot.head->serial + ", camera " + slot.wiring->camera + ")";
}

// ---- opening, closing, health and hotplug ----------------------------------------------------

Status HardwareRig::doOpen() {
  // Rig::open does not close after a failed open: what was opened is let go here.
  auto ok = openDevices();
  if (!ok) doClose();
  return ok;
}

Status HardwareRig::openDevices() {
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
  bus_->setHotplugHandler([this](const HeadControllerBus::Arrival& arrival) {
    std::lock_guard lock(busEventsMutex_);
    busEvents_.push_back({arrival.serial, arrival.arrived, std::nullopt});
  });
  bus_->setStatusHandler([this](const std::string& serial, const ControllerStatus& status) {
    std::lock_guard lock(busEventsMutex_);
    busEvents_.push_back({serial, std::nullopt, status});
  });
  reopenMissingCameras();
  // The rig is opened for each scan: what changed since the last session is reported, so that
  // whoever shows the heads' state (the daemon's status) sees a head come or go between scans.
  for (auto& s : slots_) {
    const auto last = lastSession_.find(s->head->id);
    s->reportedConnected = last != lastSession_.end() ? last->second : s->connected();
    reportConnection(*s, s->connected() ? "back" : "missing");
  }
  if (auto ok = lines_->setLamp(Lamp::Idle); !ok) return fail(ok.error().context("the GPIO board's lamps"));
  auto open = lines_->safetyOpen();
  if (!open) return fail(open.error().context("the GPIO board's safety lines"));
  if (*open) emit({RigEventKind::InterlockOpened, clock().now(), "", "the door interlock or the emergency stop is open"});
  return {};
}

void HardwareRig::doClose() {
  if (bus_ != nullptr) {
    bus_->setHotplugHandler({});
    bus_->setStatusHandler({});
  }
  projectorsOff(false);
  for (auto& s : slots_) {
    if (s->camera != nullptr) s->camera->stop();
    lastSession_[s->head->id] = s->reportedConnected;
  }
  bus_.reset();  // joins the bus's thread: no handler runs from here on
  slots_.clear();
  {
    std::lock_guard lock(busEventsMutex_);
    busEvents_.clear();
  }
  if (lines_ != nullptr) (void)lines_->setLamp(Lamp::Idle);
  lines_.reset();
}

void HardwareRig::reportConnection(HeadSlot& s, const std::string& why) {
  const bool connected = s.connected();
  if (connected == s.reportedConnected) return;
  s.reportedConnected = connected;
  emit({connected ? RigEventKind::HeadReconnected : RigEventKind::HeadDisconnected, clock().now(), s.head->id,
        describe(s) + ": " + why});
}

void HardwareRig::cameraLost(HeadSlot& s, const Error& error) {
  s.cameraProblem = error.message;
  if (s.camera != nullptr) s.camera->stop();
  s.camera.reset();
  reportConnection(s, "camera lost: " + error.message);
}

void HardwareRig::reopenMissingCameras() {
  const bool opening = state() == State::Closed;  // doOpen reports what changed since the last session
  for (auto& s : slots_) {
    if (s->camera != nullptr) continue;
    auto camera = devices_->openCamera(*s->wiring);
    if (!camera) {
      s->cameraProblem = camera.error().message;
      continue;
    }
    s->camera = std::move(*camera);
    s->cameraProblem.clear();
    if (!opening) reportConnection(*s, "camera back");
  }
}

void HardwareRig::handleBusEvents() {
  std::vector<BusEvent> events;
  {
    std::lock_guard lock(busEventsMutex_);
    events.swap(busEvents_);
  }
  for (const BusEvent& event : events) {
    HeadSlot* s = slotOfSerial(event.serial);
    if (s == nullptr) continue;  // a controller the rig does not name
    if (event.arrived) reportConnection(*s, *event.arrived ? "controller back on the USB bus" : "controller left the USB bus");
    if (!event.status) continue;
    const std::uint16_t raised = event.status->faults & ~s->reportedFaults;
    s->reportedFaults = event.status->faults;
    if (raised != 0)
      emit({RigEventKind::HeadFault, clock().now(), s->head->id,
            describe(*s) + ": " + faultText(raised) + ", " + celsius(event.status->temperatureC)});
  }
}

Result<std::vector<HeadInfo>> HardwareRig::doHeads() {
  (void)watchSafety(Microseconds::zero(), false);  // the bus's reports and the interlock's state, up to date
  reopenMissingCameras();
  std::vector<HeadInfo> heads;
  for (auto& s : slots_) {
    HeadInfo info{s->head->id, s->head->serial, s->connected(), ""};
    if (!s->controller->connected()) {
      info.status = "projector controller " + s->head->serial + " is not on the USB bus";
    } else if (s->camera == nullptr) {
      info.status = s->cameraProblem;
    } else if (auto status = s->controller->status(); !status) {
      info.status = status.error().message;
    } else {
      const std::string faults = faultText(status->faults);
      info.status = (faults.empty() ? std::string("ok") : faults) + ", " + celsius(status->temperatureC);
    }
    heads.push_back(std::move(info));
  }
  return heads;
}

// ---- configuration -------------------------------------------------------------------------

int HardwareRig::exposureOf(const HeadSlot& slot) const {
  const auto it = configuration().exposureUs.find(slot.head->id);
  return it != configuration().exposureUs.end() ? it->second : slot.head->camera.exposureUs;
}

Result<ControllerIdentity> HardwareRig::checkIdentity(HeadSlot& s) {
  auto identity = s.controller->identify();
  if (!identity) return fail(identity.error().context(describe(s)));
  const CameraModel& projector = s.head->projector.model;
  const int patterns = wiring_.rig.patterns.frameCount();
  if (identity->patternCount < patterns || identity->projectorWidth != projector.width ||
      identity->projectorHeight != projector.height)
    return fail(ErrorCode::Device, describe(s) + ": the controller holds " + std::to_string(identity->patternCount) +
                                       " patterns for a " + std::to_string(identity->projectorWidth) + "x" +
                                       std::to_string(identity->projectorHeight) + " projector; rig " + wiring_.rig.name +
                                       " needs " + std::to_string(patterns) + " for " + std::to_string(projector.width) +
                                       "x" + std::to_string(projector.height));
  return identity;
}

// Each capture sends its heads' exposure sync itself: configuring checks what the controllers are.
Status HardwareRig::doConfigure(const RigConfiguration&) {
  for (auto& s : slots_) {
    if (!s->connected()) continue;
    if (auto ok = checkIdentity(*s); !ok) return fail(ok.error());
  }
  return {};
}

// ---- safety --------------------------------------------------------------------------------

void HardwareRig::projectorsOff(bool litOnly) {
  for (auto& s : slots_) {
    if ((litOnly && !s->lit) || !s->controller->connected()) continue;
    if (auto ok = s->setProjector(0); !ok)
      log()->error("{}: could not turn the projector off: {}", describe(*s), ok.error().message);
  }
}

Status HardwareRig::watchSafety(Microseconds timeout, bool failOnOpening) {
  handleBusEvents();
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
        const bool allOff = std::ranges::none_of(slots_, [](const auto& s) { return s->lit; });
        opened = event.line + " opened: " + (allOff ? "every lit projector off " : "projectors turned off (not every one answered) ") +
                 milliseconds(clock().now() - event.timestamp) + " after the edge";
        log()->warn("{}", opened);
        emit({RigEventKind::InterlockOpened, event.timestamp, "", opened});
        break;
      }
      case LineEvent::Kind::SafetyClosed: {
        // The door shut with the emergency stop still pressed is not closed.
        auto open = lines_->safetyOpen();
        if (open && !*open) emit({RigEventKind::InterlockClosed, event.timestamp, "", event.line + " closed"});
        break;
      }
    }
  }
  if (!opened.empty() && failOnOpening) return fail(ErrorCode::Interlock, opened + "; capture stopped");
  return {};
}

Status HardwareRig::checkSafetyClosed(std::string_view what) {
  auto open = lines_->safetyOpen();
  if (!open) return fail(open.error().context("the GPIO board's safety lines"));
  if (!*open) return {};
  if (!interlockOpen()) emit({RigEventKind::InterlockOpened, clock().now(), "", "the door interlock or the emergency stop is open"});
  return fail(ErrorCode::Interlock, std::string(what) + ": the door interlock or the emergency stop is open: close it first");
}

Status HardwareRig::waitUntil(Microseconds deadline) {
  for (auto now = clock().now(); now < deadline; now = clock().now()) {
    if (abortRequested()) return fail(ErrorCode::Aborted, "capture aborted");
    if (auto ok = watchSafety(std::min(kSafetyPoll, deadline - now)); !ok) return ok;
  }
  return {};
}

// ---- capture -------------------------------------------------------------------------------

Status HardwareRig::startCamera(HeadSlot& s) {
  CameraSettings settings;
  settings.width = s.head->camera.model.width;
  settings.height = s.head->camera.model.height;
  settings.exposureUs = exposureOf(s);
  settings.gain = wiring_.cameraGain;
  s.lastSequence.reset();
  if (auto ok = s.camera->start(settings); !ok) {
    if (ok.error().code == ErrorCode::Disconnected) cameraLost(s, ok.error());
    return fail(ok.error().context(describe(s)));
  }
  return {};
}

Status HardwareRig::stopHeads(const std::vector<HeadSlot*>& slots) {
  Status first;
  for (HeadSlot* s : slots) {
    // One the safety path has already turned off is not held up with a second request.
    if (s->lit && s->controller->connected()) {
      if (auto ok = s->setProjector(0); !ok && first) first = fail(ok.error().context(describe(*s)));
    }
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
    if (!frame) {
      if (frame.error().code == ErrorCode::Timeout) continue;
      if (frame.error().code == ErrorCode::Disconnected) cameraLost(s, frame.error());
      return fail(frame.error().context(describe(s)));
    }
    // A frame stamped, on the rig's clock, before this trigger was exposed by no trigger of
    // ours (one left from starting the stream, or a glitch on the line): it is not this
    // pattern's. A driver stamping on another clock is not judged by its stamps.
    const bool onOurClock = frame->timestamp >= scanStart_ && frame->timestamp <= clock().now();
    if (onOurClock && frame->timestamp < triggeredAt) {
      log()->warn("{}: dropped a frame exposed before its trigger", describe(s));
      continue;
    }
    // One frame per trigger: a gap in the driver's count is a frame lost, after which frames and
    // patterns would be out of step.
    if (s.lastSequence && frame->sequence != *s.lastSequence + 1)
      return fail(ErrorCode::Corrupt, describe(s) + ": the camera lost a frame (its frame " + std::to_string(frame->sequence) +
                                          " came after " + std::to_string(*s.lastSequence) + ")");
    s.lastSequence = frame->sequence;
    if (!onOurClock) frame->timestamp = clock().now();
    return frame;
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
    frames.push_back({s->head->id, index, pattern, exposureOf(*s), frame->timestamp - scanStart_,
                      std::move(frame->image)});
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
  // Edges from before this capture are reported, not held against it: the lines' level decides.
  if (auto ok = watchSafety(Microseconds::zero(), false); !ok) return ok;
  if (auto ok = checkSafetyClosed("capture"); !ok) return ok;

  const auto captured = [&]() -> Status {
    if (auto ok = lines_->setLamp(Lamp::Capturing); !ok) return fail(ok.error().context("the GPIO board's lamps"));
    // Every camera first (a camera can take a while to start streaming), then the projectors,
    // the lines looked at before each request.
    for (HeadSlot* s : active) {
      if (auto ok = startCamera(*s); !ok) return ok;
    }
    for (HeadSlot* s : active) {
      if (auto ok = watchSafety(Microseconds::zero()); !ok) return ok;
      if (auto ok = s->controller->setExposureSync(exposureOf(*s), wiring_.strobeDelayUs); !ok)
        return fail(ok.error().context(describe(*s)));
      if (auto ok = watchSafety(Microseconds::zero()); !ok) return ok;
      if (auto ok = s->setProjector(wiring_.projectorPerMille); !ok) return fail(ok.error().context(describe(*s)));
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
  (void)lines_->setLamp((captured && stopped) || aborted ? Lamp::Idle : Lamp::Fault);
  if (!captured) return captured;
  return stopped;
}

// ---- self test -----------------------------------------------------------------------------

Result<CameraFrame> HardwareRig::selfTestFrame(HeadSlot& s, int patternIndex, int intensityPerMille, Microseconds frameTimeout) {
  if (auto ok = s.controller->selectPattern(patternIndex); !ok) return fail(ok.error().context(describe(s)));
  if (auto ok = watchSafety(Microseconds::zero()); !ok) return fail(ok.error());
  if (auto ok = s.setProjector(intensityPerMille); !ok) return fail(ok.error().context(describe(s)));
  if (auto ok = waitUntil(nextTrigger_); !ok) return fail(ok.error());
  if (auto ok = lines_->pulseTrigger(wiring_.triggerPulse); !ok) return fail(ok.error().context("the trigger line"));
  const auto triggered = clock().now();
  nextTrigger_ = triggered + Microseconds(std::int64_t(std::ceil(1e6 / s.head->camera.fps)));
  auto frame = awaitFrame(s, triggered, triggered + frameTimeout);
  if (auto ok = s.setProjector(0); !ok && frame) return fail(ok.error().context(describe(s)));
  return frame;
}

Result<HeadSelfTest> HardwareRig::selfTestHead(HeadSlot& s, Microseconds frameTimeout) {
  HeadSelfTest t;
  t.headId = s.head->id;
  // A problem of the head's is a finding; an opened safety line or an abort ends the test.
  const auto finding = [&](const Error& error) -> Status {
    if (endsTheRun(error)) return fail(error);
    t.problems.push_back(error.message);
    return {};
  };
  if (auto identity = checkIdentity(s); !identity) {
    if (auto ok = finding(identity.error()); !ok) return fail(ok.error());
  } else {
    t.identity = scanstation::describe(*identity);
  }
  if (auto status = s.controller->status(); !status) {
    if (auto ok = finding(status.error()); !ok) return fail(ok.error());
  } else {
    t.temperatureC = status->temperatureC;
    for (const auto& name : faultNames(status->faults)) t.problems.push_back("controller reports: " + name);
  }
  if (auto ok = checkSafetyClosed("self test"); !ok) return fail(ok.error());
  if (auto ok = startCamera(s); !ok) {
    if (auto found = finding(ok.error()); !found) return fail(found.error());
    return t;
  }
  const auto result = [&]() -> Status {
    auto dark = selfTestFrame(s, int(patternIndexOf(wiring_.rig.patterns, PatternKind::Black)), 0, frameTimeout);
    if (!dark) return finding(dark.error());
    auto lit = selfTestFrame(s, int(patternIndexOf(wiring_.rig.patterns, PatternKind::White)), wiring_.projectorPerMille,
                             frameTimeout);
    if (!lit) return finding(lit.error());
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
    return {};
  }();
  (void)stopHeads({&s});
  if (!result) return fail(result.error());
  t.passed = t.problems.empty();
  return t;
}

Result<std::vector<HeadSelfTest>> HardwareRig::selfTest(Microseconds frameTimeout) {
  if (state() != State::Open && state() != State::Configured)
    return fail(ErrorCode::InvalidState, "self test: the rig must be open, and not capturing");
  auto heads = doHeads();
  if (!heads) return fail(heads.error());
  if (auto ok = checkSafetyClosed("self test"); !ok) return fail(ok.error());
  (void)lines_->setLamp(Lamp::Capturing);
  std::vector<HeadSelfTest> results;
  nextTrigger_ = clock().now();
  scanStart_ = clock().now();
  for (auto& s : slots_) {
    if (!s->connected()) {
      HeadSelfTest t;
      t.headId = s->head->id;
      t.problems.push_back(std::ranges::find(*heads, s->head->id, &HeadInfo::id)->status);
      results.push_back(std::move(t));
      continue;
    }
    auto t = selfTestHead(*s, frameTimeout);
    if (!t) {
      (void)lines_->setLamp(Lamp::Fault);
      return fail(t.error().context("self test of " + describe(*s)));
    }
    results.push_back(std::move(*t));
  }
  (void)lines_->setLamp(std::ranges::all_of(results, &HeadSelfTest::passed) ? Lamp::Idle : Lamp::Fault);
  return results;
}

}  // namespace scanstation
