#include "fake_booth.hpp"

#include <algorithm>

namespace scanstation::testing {

class FakeBooth::Lines final : public StationLines {
 public:
  explicit Lines(std::shared_ptr<FakeBooth> booth) : booth_(std::move(booth)) {}

  Status pulseTrigger(Microseconds width) override {
    booth_->pulse(width);
    return {};
  }
  Status setLamp(Lamp lamp) override {
    auto lock = booth_->lock();
    if (booth_->failingLampChanges > 0) {
      --booth_->failingLampChanges;
      return fail(ErrorCode::Io, "LAMP line: Input/output error");
    }
    booth_->lamps_.push_back(lamp);
    return {};
  }
  Result<bool> safetyOpen() override {
    auto lock = booth_->lock();
    collect();
    return !booth_->openLines_.empty();
  }
  Result<std::vector<LineEvent>> events(Microseconds timeout) override {
    std::vector<LineEvent> events;
    {
      auto lock = booth_->lock();
      events = collect();
    }
    if (!events.empty() || timeout == Microseconds::zero()) return events;
    // Sleep until the next edge or the timeout, whichever is first, as poll() would.
    Microseconds wake = booth_->clock_->now() + timeout;
    {
      auto lock = booth_->lock();
      if (!booth_->edges_.empty()) wake = std::min(wake, booth_->edges_.front().at);
    }
    booth_->clock_->sleepUntil(wake);
    auto lock = booth_->lock();
    return collect();
  }

 private:
  std::vector<LineEvent> collect() {
    std::vector<LineEvent> events;
    auto& edges = booth_->edges_;
    while (!edges.empty() && edges.front().at <= booth_->clock_->now()) {
      const Edge& edge = edges.front();
      if (edge.opens) booth_->openLines_.insert(edge.line);
      else booth_->openLines_.erase(edge.line);
      events.push_back({edge.opens ? LineEvent::Kind::SafetyOpened : LineEvent::Kind::SafetyClosed, edge.line, "", edge.at});
      edges.erase(edges.begin());
    }
    return events;
  }
  std::shared_ptr<FakeBooth> booth_;
};

class FakeBooth::FakeController final : public HeadController {
 public:
  FakeController(std::shared_ptr<FakeBooth> booth, std::string serial) : booth_(std::move(booth)), serial_(std::move(serial)) {}

  const std::string& serial() const override { return serial_; }
  bool connected() const override {
    auto lock = booth_->lock();
    return booth_->controllers_.at(serial_).present;
  }
  Result<ControllerIdentity> identify() override {
    return request([](Controller& c) -> Result<ControllerIdentity> { return c.identity; });
  }
  Status selectPattern(int index) override {
    return request([&](Controller& c) -> Status {
      if (c.stallOnPattern == index) return fail(ErrorCode::Device, "SELECT_PATTERN " + std::to_string(index) + " refused (STALL)");
      c.pattern = index;
      return {};
    });
  }
  Status setProjector(int intensity) override {
    return request([&](Controller& c) -> Status {
      c.intensity = intensity;
      c.intensities.emplace_back(booth_->clock_->now(), intensity);
      return {};
    });
  }
  Status setExposureSync(int exposureUs, int) override {
    return request([&](Controller& c) -> Status {
      c.exposureUs = exposureUs;
      return {};
    });
  }
  Result<ControllerStatus> status() override {
    return request([](Controller& c) -> Result<ControllerStatus> {
      ControllerStatus s;
      s.temperatureC = c.temperatureC;
      s.faults = c.faults;
      s.pattern = c.pattern;
      s.intensityPerMille = c.intensity;
      return s;
    });
  }
  Status clearFaults(std::uint16_t faults) override {
    return request([&](Controller& c) -> Status {
      c.faults &= std::uint16_t(~faults);
      return {};
    });
  }

 private:
  // Each request takes its time on the bus, then acts on the controller if it is plugged in.
  template <typename F>
  auto request(F&& act) -> decltype(act(std::declval<Controller&>())) {
    booth_->clock_->sleepUntil(booth_->clock_->now() + kRequestCost);
    auto lock = booth_->lock();
    Controller& c = booth_->controllers_.at(serial_);
    if (!c.present) return fail(ErrorCode::Disconnected, "controller " + serial_ + " is not on the USB bus");
    return act(c);
  }
  std::shared_ptr<FakeBooth> booth_;
  std::string serial_;
};

class FakeBooth::Bus final : public HeadControllerBus {
 public:
  explicit Bus(std::shared_ptr<FakeBooth> booth) : booth_(std::move(booth)) {}

  Result<std::vector<std::string>> list() override {
    auto lock = booth_->lock();
    std::vector<std::string> serials;
    for (const auto& [serial, c] : booth_->controllers_)
      if (c.present) serials.push_back(serial);
    return serials;
  }
  Result<std::shared_ptr<HeadController>> controller(const std::string& serial) override {
    auto lock = booth_->lock();
    if (!booth_->controllers_.contains(serial)) booth_->controllers_[serial].present = false;
    return std::shared_ptr<HeadController>(std::make_shared<FakeController>(booth_, serial));
  }
  void setHotplugHandler(std::function<void(const Arrival&)> handler) override {
    auto lock = booth_->lock();
    booth_->hotplug_ = std::move(handler);
  }
  void setStatusHandler(std::function<void(const std::string&, const ControllerStatus&)> handler) override {
    auto lock = booth_->lock();
    booth_->status_ = std::move(handler);
  }

 private:
  std::shared_ptr<FakeBooth> booth_;
};

class FakeBooth::FakeCamera final : public scanstation::Camera {
 public:
  FakeCamera(std::shared_ptr<FakeBooth> booth, std::string name) : booth_(std::move(booth)), name_(std::move(name)) {
    identity_.path = "/dev/v4l/by-id/fake-" + name_;
    identity_.serial = name_;
  }

  const CameraIdentity& identity() const override { return identity_; }
  Status start(const CameraSettings&) override {
    auto lock = booth_->lock();
    auto& c = booth_->cameras_.at(name_);
    if (!c.present) return fail(ErrorCode::Disconnected, "camera " + name_ + " is gone");
    c.streaming = true;
    c.triggered = 0;
    c.nextSequence = 0;
    c.pending.clear();
    if (c.strayFrameOnStart) {
      const Head& head = *booth_->wiring_.rig.findHead(c.headId);
      CameraFrame stray;
      stray.image = GrayImage(head.camera.model.width, head.camera.model.height, 1);
      stray.sequence = c.nextSequence++;
      stray.timestamp = booth_->clock_->now();
      c.pending.emplace_back(stray.timestamp, std::move(stray));
    }
    return {};
  }
  Result<CameraFrame> waitFrame(Microseconds timeout) override {
    Microseconds due;
    {
      auto lock = booth_->lock();
      auto& c = booth_->cameras_.at(name_);
      if (c.interrupted) {
        c.interrupted = false;
        return fail(ErrorCode::Aborted, "interrupted");
      }
      if (!c.present) return fail(ErrorCode::Disconnected, "camera " + name_ + ": No such device");
      due = c.pending.empty() ? Microseconds::max() : c.pending.front().first;
    }
    const auto now = booth_->clock_->now();
    if (due > now + timeout) {
      booth_->clock_->sleepUntil(now + timeout);
      return fail(ErrorCode::Timeout, "camera " + name_ + ": no frame");
    }
    booth_->clock_->sleepUntil(due);
    auto lock = booth_->lock();
    auto& c = booth_->cameras_.at(name_);
    CameraFrame frame = std::move(c.pending.front().second);
    c.pending.pop_front();
    return frame;
  }
  void interrupt() override {
    auto lock = booth_->lock();
    booth_->cameras_.at(name_).interrupted = true;
  }
  void stop() override {
    auto lock = booth_->lock();
    auto& c = booth_->cameras_.at(name_);
    c.streaming = false;
    c.pending.clear();
  }

 private:
  std::shared_ptr<FakeBooth> booth_;
  std::string name_;
  CameraIdentity identity_;
};

FakeBooth::FakeBooth(const StationWiring& wiring, std::shared_ptr<FakeClock> clock) : wiring_(wiring), clock_(std::move(clock)) {
  for (const HeadWiring& head : wiring.heads) {
    const Head& rigHead = *wiring.rig.findHead(head.headId);
    Controller& c = controllers_[rigHead.serial];
    c.identity = {1, 1, 3, 0x1f, wiring.rig.patterns.frameCount(), rigHead.projector.model.width,
                  rigHead.projector.model.height, rigHead.serial};
    cameras_[head.camera].headId = head.headId;
  }
}

Result<std::unique_ptr<StationLines>> FakeBooth::openLines(const StationWiring&) {
  return std::unique_ptr<StationLines>(std::make_unique<Lines>(shared_from_this()));
}

Result<std::unique_ptr<HeadControllerBus>> FakeBooth::openControllerBus() {
  return std::unique_ptr<HeadControllerBus>(std::make_unique<Bus>(shared_from_this()));
}

Result<std::unique_ptr<scanstation::Camera>> FakeBooth::openCamera(const HeadWiring& head) {
  auto lock = this->lock();
  if (!cameras_.at(head.camera).present) return fail(ErrorCode::NotFound, "no camera with serial " + head.camera);
  return std::unique_ptr<scanstation::Camera>(std::make_unique<FakeCamera>(shared_from_this(), head.camera));
}

void FakeBooth::safetyEdge(Microseconds at, std::string line, bool opens) {
  auto lock = this->lock();
  edges_.push_back({at, std::move(line), opens});
  std::ranges::stable_sort(edges_, {}, &Edge::at);
}

void FakeBooth::plugController(const std::string& serial, bool present) {
  std::function<void(const HeadControllerBus::Arrival&)> handler;
  {
    auto lock = this->lock();
    controllers_.at(serial).present = present;
    if (!present) controllers_.at(serial).intensity = 0;
    handler = hotplug_;
  }
  if (handler) handler({serial, present});
}

void FakeBooth::reportStatus(const std::string& serial) {
  std::function<void(const std::string&, const ControllerStatus&)> handler;
  ControllerStatus status;
  {
    auto lock = this->lock();
    const Controller& c = controllers_.at(serial);
    status.temperatureC = c.temperatureC;
    status.faults = c.faults;
    status.intensityPerMille = c.intensity;
    status.pattern = c.pattern;
    handler = status_;
  }
  if (handler) handler(serial, status);
}

void FakeBooth::pulse(Microseconds width) {
  clock_->sleepUntil(clock_->now() + width);
  auto lock = this->lock();
  const auto at = clock_->now();
  triggers_.push_back(at);
  for (auto& [name, camera] : cameras_) {
    if (!camera.present || !camera.streaming) continue;
    const std::uint32_t sequence = camera.triggered++;
    if (camera.unplugAtFrame == sequence) {
      camera.present = false;
      continue;
    }
    if (camera.skipSequenceAt == sequence) ++camera.nextSequence;
    const std::uint32_t driverSequence = camera.nextSequence++;
    if (camera.loseFrame == sequence) continue;
    const Head& head = *wiring_.rig.findHead(camera.headId);
    const Controller& projector = controllers_.at(head.serial);
    CameraFrame frame;
    frame.image = GrayImage(head.camera.model.width, head.camera.model.height, greyOf(projector.pattern, projector.lightFailed ? 0 : projector.intensity));
    frame.sequence = driverSequence;
    frame.timestamp = at + Microseconds(projector.exposureUs);
    camera.pending.emplace_back(frame.timestamp + kReadout, std::move(frame));
  }
}

}  // namespace scanstation::testing
