#include "scanstation/drivers/rig_event.hpp"

namespace scanstation {

std::string_view toString(RigEventKind kind) {
  switch (kind) {
    case RigEventKind::InterlockOpened: return "interlock-opened";
    case RigEventKind::InterlockClosed: return "interlock-closed";
    case RigEventKind::HeadDisconnected: return "head-disconnected";
    case RigEventKind::HeadReconnected: return "head-reconnected";
    case RigEventKind::HeadTimeout: return "head-timeout";
    case RigEventKind::FrameCorrupt: return "frame-corrupt";
    case RigEventKind::HeadFault: return "head-fault";
    case RigEventKind::CaptureAborted: return "capture-aborted";
  }
  return "unknown";
}

}  // namespace scanstation
