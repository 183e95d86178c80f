#include "scanstation/pipeline/rig_address.hpp"

#include "scanstation/simulators/simulated_rig.hpp"

namespace scanstation {

Result<std::unique_ptr<Rig>> createRig(std::string_view address, std::shared_ptr<Clock> clock) {
  if (address.starts_with("sim:")) {
    auto options = parseSimulatedRigAddress(address);
    if (!options) return fail(options.error());
    auto rig = SimulatedRig::create(std::move(*options), std::move(clock));
    if (!rig) return fail(rig.error());
    return std::unique_ptr<Rig>(std::move(*rig));
  }
  if (address == "hardware")
    return fail(ErrorCode::Unsupported,
                "rig address 'hardware': the hardware rig is not available yet (no backend in drivers/); "
                "use sim:RECORDING_FOLDER");
  return fail(ErrorCode::Unsupported, "rig address '" + std::string(address) +
                                          "': unknown backend (this build has sim:RECORDING_FOLDER)");
}

}  // namespace scanstation
