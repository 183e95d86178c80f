#pragma once
// What the hardware rig needs of the station's GPIO board: the trigger line that fires every
// head of a group, the door interlock and emergency stop, the heads' camera strobes and the
// status lamps. The libgpiod backend (drivers/gpio) implements it; the hardware rig's tests use
// an in-memory one.

#include <string>
#include <vector>

#include "scanstation/common/clock.hpp"
#include "scanstation/common/error.hpp"

namespace scanstation {

enum class Lamp { Idle, Capturing, Fault };

struct LineEvent {
  enum class Kind {
    SafetyOpened,  // the door interlock or the emergency stop opened
    SafetyClosed,  // it closed again
    Strobe,        // a head's camera started an exposure
  };
  Kind kind = Kind::SafetyOpened;
  std::string line;    // the line's name ("DOOR_INTERLOCK")
  std::string headId;  // for a strobe: whose camera
  Microseconds timestamp{0};  // the kernel's, on CLOCK_MONOTONIC
};

class StationLines {
 public:
  virtual ~StationLines() = default;
  // One trigger pulse: the line high for `width`, then low again.
  virtual Status pulseTrigger(Microseconds width) = 0;
  // Lights `lamp` and puts the other two out.
  virtual Status setLamp(Lamp lamp) = 0;
  // Whether the door interlock or the emergency stop is open now (read from the lines).
  virtual Result<bool> safetyOpen() = 0;
  // The edges seen since the last call, oldest first; waits up to `timeout` for the first
  // when there is none yet (a zero timeout only collects).
  virtual Result<std::vector<LineEvent>> events(Microseconds timeout) = 0;
};

}  // namespace scanstation
