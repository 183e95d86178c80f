#include "scanstation/pipeline/rig_address.hpp"

#include "scanstation/drivers/hardware/station_wiring.hpp"
#include "scanstation/drivers/hardware/system_devices.hpp"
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
  if (address.starts_with("hardware:")) {
    auto wiring = loadStationWiring(std::string(address.substr(9)));
    if (!wiring) return fail(wiring.error());
    auto devices = systemHardwareDevices(clock);
    return std::unique_ptr<Rig>(HardwareRig::create(std::move(*wiring), std::move(devices), std::move(clock)));
  }
  return fail(ErrorCode::Unsupported, "rig address '" + std::string(address) +
                                          "': unknown backend (expected sim:RECORDING_FOLDER[?faults] or "
                                          "hardware:STATION_WIRING, a config/stations/*.toml)");
}

}  // namespace scanstation
