#pragma once
// A garment's coarse surface from its rings, level by level, each ring named by the body part it
// goes round: rings of one part are joined level to level, and where a part stops, its ring joins
// the part it merges into (sleeves and the shirt's body into the shoulders, trouser legs into the
// seat). Shared by library patterns and sketched garments.

#include <string_view>
#include <vector>

#include "garment_rings.hpp"
#include "scanstation/body/segmentation.hpp"
#include "scanstation/common/error.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::garment {

struct PartRing {
  body::BodyPart part;
  Ring ring;
  std::vector<body::Point2> body;  // the section it was grown from
};

struct PartLevel {
  float y = 0;
  std::vector<PartRing> rings;
};

// The keys in [low, high] (edges exactly, and where the body's topology changes), and between them
// levels at most `spacingMm` apart; keys nearer than 2 mm to the one below are left out.
std::vector<float> levelsBetween(float low, float high, std::vector<float> keys, float spacingMm);

struct WovenParts {
  TriangleMesh mesh;
  std::vector<body::BodyPart> faceParts;  // a triangle covers the part of its lowest ring
  std::vector<std::uint32_t> vertexLevels;  // per vertex: the index of its level
};

// Levels without rings are skipped. Fails, naming `garment`, when fewer than two levels have rings
// or nothing could be woven.
Result<WovenParts> weaveParts(const std::vector<PartLevel>& levels, std::string_view garment);

bool isArm(body::BodyPart p);
bool isLeg(body::BodyPart p);
bool isTrunk(body::BodyPart p);  // the torso or the chest

}  // namespace scanstation::garment
