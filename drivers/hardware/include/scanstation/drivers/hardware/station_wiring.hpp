#pragma once
// How a station's devices are wired to its rig's heads: which camera (by serial or stable
// path) and which camera strobe line belong to each head, the GPIO board's lines, and the
// settings the hardware rig drives them with. The head's projector controller is the one whose
// serial the rig definition gives the head. Loaded from config/stations/*.toml (documented in
// config/stations/README.md); every error names the file, the line and the key.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/common/clock.hpp"
#include "scanstation/drivers/gpio/gpio_station_lines.hpp"
#include "scanstation/rig/rig_definition.hpp"

namespace scanstation {

struct HeadWiring {
  std::string headId;
  std::string camera;  // the camera's serial, or a path under /dev (a stable /dev/v4l/by-path/ link)
  std::string strobe;  // the GPIO line of the camera's strobe output; empty where not wired
};

struct StationWiring {
  std::filesystem::path rigFile;
  RigDefinition rig;
  StationLineNames lines;  // the GPIO board's lines, the heads' strobes among them
  Microseconds triggerPulse{100};
  int projectorPerMille = 1000;   // the projectors' intensity while they show patterns
  int strobeDelayUs = 0;          // when each camera's exposure starts after its trigger edge
  std::optional<int> cameraGain;  // unset: each camera keeps its own
  std::vector<HeadWiring> heads;  // one per head of the rig, in the rig's order

  const HeadWiring* findHead(std::string_view id) const;
};

Result<StationWiring> loadStationWiring(const std::filesystem::path& file);
// `source` names the text in messages; a relative `rig` is taken from `source`'s folder.
Result<StationWiring> parseStationWiring(std::string_view text, const std::filesystem::path& source);

}  // namespace scanstation
