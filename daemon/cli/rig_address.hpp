#pragma once
// Chooses the rig backend from an address, as the daemon's config does: sim:PATH replays a
// recording; hardware backends join here as they are built (drivers/).

#include <memory>
#include <string_view>

#include "scanstation/drivers/rig.hpp"

namespace scanstation::cli {

Result<std::unique_ptr<Rig>> createRig(std::string_view address, std::shared_ptr<Clock> clock);

}  // namespace scanstation::cli
