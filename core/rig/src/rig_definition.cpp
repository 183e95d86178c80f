#include "scanstation/rig/rig_definition.hpp"

#include <algorithm>

namespace scanstation {

const Head* RigDefinition::findHead(std::string_view id) const {
  const auto it = std::ranges::find(heads, id, &Head::id);
  return it == heads.end() ? nullptr : &*it;
}

double RigDefinition::groupDurationSeconds(std::size_t group) const {
  double slowestFps = 0;
  for (const auto& id : schedule.at(group)) {
    const Head* head = findHead(id);
    if (head == nullptr) continue;
    slowestFps = slowestFps == 0 ? head->camera.fps : std::min(slowestFps, head->camera.fps);
  }
  return slowestFps > 0 ? patterns.frameCount() / slowestFps : 0.0;
}

double RigDefinition::captureDurationSeconds() const {
  double total = 0;
  for (std::size_t g = 0; g < schedule.size(); ++g) total += groupDurationSeconds(g);
  return total;
}

std::optional<std::size_t> RigDefinition::groupOf(std::string_view headId) const {
  for (std::size_t g = 0; g < schedule.size(); ++g) {
    if (std::ranges::find(schedule[g], headId) != schedule[g].end()) return g;
  }
  return std::nullopt;
}

}  // namespace scanstation
