#include "part_weave.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <ranges>

#include "scanstation/body/ring_weave.hpp"

namespace scanstation::garment {

using body::BodyPart;

bool isArm(BodyPart p) { return p == BodyPart::LeftArm || p == BodyPart::RightArm; }
bool isLeg(BodyPart p) { return p == BodyPart::LeftLeg || p == BodyPart::RightLeg; }
bool isTrunk(BodyPart p) { return p == BodyPart::Torso || p == BodyPart::Chest; }

namespace {

constexpr float minLevelGapMm = 2;

// Whether a ring of `lower`'s part may merge into one of `upper`'s at the next level, when no ring
// of its own part goes on there: arms and torso into the shoulders (or, between the two armpits'
// heights, an arm into the torso), legs into the pelvis.
bool mergesInto(BodyPart lower, BodyPart upper) {
  if (upper == BodyPart::Chest) return lower == BodyPart::Torso || isArm(lower);
  return upper == BodyPart::Torso && (isLeg(lower) || isArm(lower));
}

}  // namespace

std::vector<float> levelsBetween(float low, float high, std::vector<float> keys, float spacingMm) {
  std::erase_if(keys, [&](float y) { return y < low || y > high; });
  std::ranges::sort(keys);
  std::vector<float> out;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!out.empty() && keys[i] - out.back() < minLevelGapMm) continue;
    if (!out.empty()) {
      const float from = out.back(), gap = keys[i] - from;
      const int steps = int(std::ceil(gap / spacingMm));
      for (int s = 1; s < steps; ++s) out.push_back(from + gap * float(s) / float(steps));
    }
    out.push_back(keys[i]);
  }
  return out;
}

Result<WovenParts> weaveParts(const std::vector<PartLevel>& levels, std::string_view garment) {
  body::RingStack stack;
  std::vector<std::vector<BodyPart>> parts;
  std::vector<std::uint32_t> levelIndex;
  for (std::uint32_t l = 0; l < levels.size(); ++l) {
    if (levels[l].rings.empty()) continue;
    stack.levels.push_back({levels[l].y, {}});
    parts.emplace_back();
    levelIndex.push_back(l);
    for (const PartRing& r : levels[l].rings) {
      stack.levels.back().rings.push_back(r.ring);
      parts.back().push_back(r.part);
    }
  }
  if (stack.levels.size() < 2) return fail(ErrorCode::InvalidInput, fmt::format("{}: the body has no sections between its edges", garment));
  stack.links.resize(stack.levels.size() - 1);
  for (std::size_t k = 0; k + 1 < stack.levels.size(); ++k)
    for (std::uint32_t a = 0; a < parts[k].size(); ++a) {
      const bool goesOn = std::ranges::find(parts[k + 1], parts[k][a]) != parts[k + 1].end();
      for (std::uint32_t c = 0; c < parts[k + 1].size(); ++c)
        if (goesOn ? parts[k + 1][c] == parts[k][a] : mergesInto(parts[k][a], parts[k + 1][c])) stack.links[k].push_back({a, c});
    }
  body::WovenRings woven = body::weaveRings(stack, body::RingEnds::Open);
  if (woven.mesh.triangles.empty()) return fail(ErrorCode::InvalidInput, fmt::format("{}: no surface could be woven", garment));
  WovenParts out{std::move(woven.mesh), {}, {}};
  out.vertexLevels.reserve(woven.origins.size());
  for (const body::RingPoint& o : woven.origins) out.vertexLevels.push_back(levelIndex[o.level]);
  // A triangle covers the part of its lower ring: where a sleeve joins the shoulders, the
  // triangles rising from the sleeve are the sleeve's.
  out.faceParts.reserve(out.mesh.triangles.size());
  for (const auto& t : out.mesh.triangles) {
    const body::RingPoint lowest = std::ranges::min(t | std::views::transform([&](std::uint32_t v) { return woven.origins[v]; }), {},
                                                    &body::RingPoint::level);
    out.faceParts.push_back(parts[lowest.level][lowest.ring]);
  }
  return out;
}

}  // namespace scanstation::garment
