#pragma once
// The simulated rig: a peer backend of the real one that replays a recording through the
// same interface, deterministically, with faults injected as configured.
//
// Address: sim:PATH[?key=value&...], with keys
//   pace=fast|real        deliver frames as fast as taken (default), or at the recorded pace
//   disconnect=HEAD:K     HEAD disconnects after delivering K frames
//   timeout=HEAD:K        HEAD's frame K never arrives (the capture times out)
//   corrupt=HEAD:K        HEAD's frame K arrives damaged (short)
//   interlock_ms=T        the door interlock opens T ms into the scan (recorded timeline)
// A fault key may be given more than once.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scanstation/drivers/rig.hpp"
#include "scanstation/io/recording.hpp"

namespace scanstation {

struct SimulatedRigOptions {
  struct FrameFault {
    std::string headId;
    std::size_t frame = 0;
  };
  std::filesystem::path recording;
  bool realTimePacing = false;
  std::vector<FrameFault> disconnects;
  std::vector<FrameFault> timeouts;
  std::vector<FrameFault> corruptions;
  std::optional<Microseconds> interlockOpensAt;
};

// Parses a sim: address; the message names the part that is wrong.
Result<SimulatedRigOptions> parseSimulatedRigAddress(std::string_view address);

class SimulatedRig final : public Rig {
 public:
  // Opens the recording's manifest (its rig becomes this rig's definition) and checks that
  // every fault names a head of it.
  static Result<std::unique_ptr<SimulatedRig>> create(SimulatedRigOptions options, std::shared_ptr<Clock> clock);

 private:
  SimulatedRig(Recording recording, SimulatedRigOptions options, std::shared_ptr<Clock> clock);

  Status doOpen() override;
  Result<std::vector<HeadInfo>> doHeads() override;
  Status doConfigure(const RigConfiguration& configuration) override;
  Status doCapture(std::size_t group, const std::vector<std::string>& heads, const FrameSink& deliver) override;
  void doClose() override {}

  // Waits on the rig's clock until `deadline`, in short steps so that abort() is prompt;
  // false when aborted.
  bool waitUntil(Microseconds deadline);
  const SimulatedRigOptions::FrameFault* findFault(const std::vector<SimulatedRigOptions::FrameFault>& faults,
                                                   const std::string& head, std::size_t frame) const;

  Recording recording_;
  SimulatedRigOptions options_;
  std::set<std::string> disconnectedByFault_;
};

}  // namespace scanstation
