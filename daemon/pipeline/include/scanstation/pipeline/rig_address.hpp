#pragma once
// Chooses the rig backend from an address, for the command-line tool and the daemon alike:
// sim:PATH[?faults] replays a recording; hardware:WIRING opens the real rig as a station wiring
// file (config/stations/*.toml) says it is wired.

#include <memory>
#include <string_view>

#include "scanstation/drivers/rig.hpp"

namespace scanstation {

Result<std::unique_ptr<Rig>> createRig(std::string_view address, std::shared_ptr<Clock> clock);

}  // namespace scanstation
