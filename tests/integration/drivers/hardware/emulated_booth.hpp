#pragma once
// A whole booth that umockdev emulates, wired as config/stations/tc2-12-test.toml says: for
// each head of the rig a camera (by its serial) and a head controller (by the rig's serial),
// and the GPIO board with the trigger, the safety lines, the lamps and a strobe per head. The
// cameras expose on the trigger line's edges and see what their own head's projector shows:
// the recording's frame of the pattern it has selected, or black while it is off. So a rig
// that let patterns and frames slip out of step would capture another scan.

#include <umockdev.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "emulated_camera.hpp"
#include "emulated_gpiochip.hpp"
#include "emulated_head_controller.hpp"
#include "scanstation/drivers/hardware/station_wiring.hpp"
#include "scanstation/io/recording.hpp"

namespace scanstation::testing {

class EmulatedBooth {
 public:
  // `recording` gives each camera its frames (a head the recording lacks sees black).
  static Result<std::unique_ptr<EmulatedBooth>> create(const StationWiring& wiring, const Recording& recording);
  ~EmulatedBooth();

  EmulatedGpioChip& board() { return *board_; }
  emulated::EmulatedHeadController& controller(const std::string& headId) { return *controllers_.at(headId); }
  EmulatedCamera& camera(const std::string& headId) { return *cameras_.at(headId); }
  // Rising edges on the trigger line so far.
  std::uint32_t triggerPulses() const;
  // When a controller's projector changed, on CLOCK_MONOTONIC (its `at` counts from when it was
  // added: this takes the moment just after, so it errs late, never early).
  Microseconds monotonicOf(const std::string& headId, Microseconds at) const { return controllerEpochs_.at(headId) + at; }

 private:
  EmulatedBooth() = default;

  const StationWiring* wiring_ = nullptr;
  UMockdevTestbed* testbed_ = nullptr;
  std::unique_ptr<EmulatedGpioChip> board_;
  std::map<std::string, std::unique_ptr<emulated::EmulatedHeadController>> controllers_;
  std::map<std::string, std::unique_ptr<EmulatedCamera>> cameras_;
  std::map<std::string, std::vector<GrayImage>> frames_;  // by head, in the pattern set's order
  std::map<std::string, Microseconds> controllerEpochs_;
};

}  // namespace scanstation::testing
