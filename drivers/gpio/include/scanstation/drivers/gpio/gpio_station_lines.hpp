#pragma once
// The station's lines on a GPIO chip through libgpiod 1.6 (docs/drivers/gpio-lines.md): the
// trigger output, the door interlock and emergency stop inputs, the heads' camera strobes and
// the three status lamps, each found by its line name on one chip.
//
// Threads: one thread drives the lines (like a Camera); nothing here waits for another thread.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "scanstation/common/clock.hpp"
#include "scanstation/common/error.hpp"
#include "scanstation/drivers/station_lines.hpp"

namespace scanstation {

// What the hardware rig reads from its wiring file.
struct StationLineNames {
  std::string chip;  // a chip name ("gpiochip0"), label ("scanstation-io") or path ("/dev/gpiochip0")
  std::string trigger = "SCAN_TRIGGER";
  std::string doorInterlock = "DOOR_INTERLOCK";
  std::string emergencyStop = "EMERGENCY_STOP";
  std::string lampIdle = "LAMP_IDLE", lampCapturing = "LAMP_CAPTURING", lampFault = "LAMP_FAULT";
  std::map<std::string, std::string> strobes;  // head id -> line name; heads without one omitted
  std::string consumer = "scanstationd";
  // Contact bounce: a safety line that opened is reported closed again only once it has stayed
  // closed this long; an opening is reported at once (fail-safe).
  Microseconds closeSettle{20'000};
};

// Opens the chip and requests every line. `clock` times the trigger pulse and the close
// settling; it must count CLOCK_MONOTONIC, as the kernel's edge timestamps do (SteadyClock does).
Result<std::unique_ptr<StationLines>> openGpioStationLines(const StationLineNames& names, std::shared_ptr<Clock> clock);

struct GpioLineInfo {
  unsigned offset = 0;
  std::string name;      // empty where the chip names none
  std::string consumer;  // who holds it; empty when free
  bool output = false;
};

struct GpioChipInfo {
  std::string name, label, path;
  std::vector<GpioLineInfo> lines;
  std::string problem;  // why it, or some of its lines, could not be read; empty when all could
};

// Every GPIO chip of the machine and its lines (for `scanstation devices`).
Result<std::vector<GpioChipInfo>> listGpioChips();

}  // namespace scanstation
