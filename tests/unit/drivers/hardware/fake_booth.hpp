#pragma once
// An in-memory booth on a fake clock, for the hardware rig's tests: controllers that keep what
// they are told, cameras that expose on the trigger line and see what their own head's
// projector shows, and the GPIO board's lines, with faults to inject. Every device costs time on
// the clock as a real one would (a USB request 200 us, a frame its exposure plus 2 ms readout),
// so the rig's timing can be measured.

#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "scanstation/drivers/hardware/hardware_rig.hpp"

namespace scanstation::testing {

class FakeBooth : public HardwareDevices, public std::enable_shared_from_this<FakeBooth> {
 public:
  static constexpr Microseconds kRequestCost{200};
  static constexpr Microseconds kReadout{2'000};

  struct Controller {
    ControllerIdentity identity;
    bool present = true;
    int intensity = 0;
    int pattern = 0;
    int exposureUs = 0;
    std::uint16_t faults = 0;
    double temperatureC = 41.5;
    bool lightFailed = false;                             // it says it is on, but nothing lights
    std::optional<int> stallOnPattern;                    // SELECT_PATTERN of this index is refused
    std::vector<std::pair<Microseconds, int>> intensities;  // every PROJECTOR request, when it came
  };
  struct Camera {
    std::string headId;
    bool present = true;
    bool streaming = false;
    bool interrupted = false;
    std::optional<std::uint32_t> loseFrame;     // this frame (counted from 0 per start) never arrives
    std::optional<std::uint32_t> unplugAtFrame;  // the device leaves instead of delivering it
    std::optional<std::uint32_t> skipSequenceAt;  // the driver's count jumps at this frame (one lost inside)
    bool strayFrameOnStart = false;               // a frame exposed by no trigger comes first
    std::uint32_t triggered = 0;
    std::uint32_t nextSequence = 0;
    std::deque<std::pair<Microseconds, CameraFrame>> pending;  // due time, frame
  };

  FakeBooth(const StationWiring& wiring, std::shared_ptr<FakeClock> clock);

  Result<std::unique_ptr<StationLines>> openLines(const StationWiring& wiring) override;
  Result<std::unique_ptr<HeadControllerBus>> openControllerBus() override;
  Result<std::unique_ptr<scanstation::Camera>> openCamera(const HeadWiring& head) override;

  // What the test sets and reads (under lock()).
  std::unique_lock<std::mutex> lock() { return std::unique_lock(mutex_); }
  Controller& controller(const std::string& serial) { return controllers_.at(serial); }
  Camera& camera(const std::string& name) { return cameras_.at(name); }
  const std::vector<Microseconds>& triggers() const { return triggers_; }
  const std::vector<Lamp>& lamps() const { return lamps_; }
  // A safety line opens (or closes) at time `at`.
  void safetyEdge(Microseconds at, std::string line, bool opens);
  // A controller leaves the bus, or returns to it (the bus's hotplug handler is called).
  void plugController(const std::string& serial, bool present);
  // A controller sends its status report (the bus's status handler is called).
  void reportStatus(const std::string& serial);
  // The next `count` lamp changes fail.
  int failingLampChanges = 0;
  // The grey a camera sees of its projector showing `pattern` at `intensity` (0: off).
  // Each pattern its own grey, white the brightest.
  static std::uint8_t greyOf(int pattern, int intensity) { return intensity == 0 ? 5 : std::uint8_t(250 - 10 * pattern); }

 private:
  class Lines;
  class Bus;
  class FakeController;
  class FakeCamera;
  friend class Lines;
  friend class Bus;
  friend class FakeController;
  friend class FakeCamera;

  void pulse(Microseconds width);

  const StationWiring& wiring_;
  std::shared_ptr<FakeClock> clock_;
  std::mutex mutex_;
  std::map<std::string, Controller> controllers_;  // by serial
  std::map<std::string, Camera> cameras_;          // by the wiring's camera name
  struct Edge {
    Microseconds at;
    std::string line;
    bool opens;
  };
  std::vector<Edge> edges_;  // not yet seen by the lines, in time order
  std::set<std::string> openLines_;
  std::vector<Microseconds> triggers_;
  std::vector<Lamp> lamps_;
  std::function<void(const HeadControllerBus::Arrival&)> hotplug_;
  std::function<void(const std::string&, const ControllerStatus&)> status_;
};

}  // namespace scanstation::testing
