#pragma once
// What a rig reports on its own, outside the result of a call: safety lines and faults.

#include <string>
#include <string_view>

#include "scanstation/common/clock.hpp"

namespace scanstation {

enum class RigEventKind {
  InterlockOpened,   // the booth door opened or the emergency stop was pressed: projectors off
  InterlockClosed,
  HeadDisconnected,
  HeadReconnected,
  HeadTimeout,       // a head's camera delivered no frame in time
  FrameCorrupt,      // a frame arrived damaged (short, wrong size)
  HeadFault,         // a head's controller reported a fault (over-temperature, lamp)
  CaptureAborted,    // abort() ended a capture
};

std::string_view toString(RigEventKind kind);

struct RigEvent {
  RigEventKind kind = RigEventKind::HeadFault;
  Microseconds timestamp{0};  // the rig's clock
  std::string headId;         // empty when the event is about the whole rig
  std::string message;
};

}  // namespace scanstation
