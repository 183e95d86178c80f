#pragma once
// Segmentation of the section stack into the parts of thesis 5.3.2 -- head, chest, torso, the
// arms and the legs -- read from the stack's topology rather than from fixed proportions alone:
// the legs are the two contours that rise from the floor until they merge (the crotch), the arms
// the two long branches that join the torso from the sides (the armpits), the head what lies
// above the narrowest neck section in the 6.7/8 H .. 7.2/8 H band. Left and right are the
// subject's: the left side is +X.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "scanstation/body/slice_stack.hpp"
#include "scanstation/common/error.hpp"

namespace scanstation::body {

enum class BodyPart : std::uint8_t { Head, Chest, Torso, LeftArm, RightArm, LeftLeg, RightLeg };
inline constexpr std::size_t bodyPartCount = 7;
std::string_view partName(BodyPart part);

enum Side : std::size_t { Left = 0, Right = 1 };

struct ContourRef {
  std::uint32_t slice = 0;
  std::uint32_t contour = 0;
  friend bool operator==(const ContourRef&, const ContourRef&) = default;
};

struct Segmentation {
  float floorY = 0;
  float crownY = 0;
  float crotchY = 0;                 // the top of the gap between the legs
  float neckY = 0;                   // the narrowest neck section
  std::array<float, 2> armpitY{};    // the top of the gap between each arm and the torso
  float chestY = 0;                  // where chest begins: the higher armpit
  std::vector<std::vector<BodyPart>> parts;  // per slice, per contour
  std::vector<ContourRef> trunk;             // crotch to crown, one contour per slice
  std::array<std::vector<ContourRef>, 2> arms;  // hand to armpit
  std::array<std::vector<ContourRef>, 2> legs;  // floor to crotch

  float stature() const { return crownY - floorY; }
  BodyPart partOf(const ContourRef& ref) const { return parts[ref.slice][ref.contour]; }
};

Result<Segmentation> segmentBody(const SliceStack& stack, const SurfaceSections& surface);

}  // namespace scanstation::body
