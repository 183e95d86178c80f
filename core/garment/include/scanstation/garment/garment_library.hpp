#pragma once
// The garment library: each pattern, its parameters, and where each sits by default on a body.
// A garment is put on at its defaults the moment a body exists; every parameter has a range on
// that body, and a value out of range is refused with the parameter's name and range.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/garment/dress_form.hpp"

namespace scanstation::garment {

enum class GarmentKind { TShirt, LongSleevedTop, TightTrousers, LooseTrousers, Shorts };

// What a length parameter is: an edge of the garment set by its height above the floor, which a
// horizontal stroke on the body sets too.
enum class ParameterKind { Ease, Edge, Density };

struct ParameterSpec {
  std::string name;
  ParameterKind kind = ParameterKind::Ease;
  std::string unit;          // "mm" or "levels"
  std::string description;   // what it is and, for an edge, where it defaults to and may go
  float value = 0;           // the default on the body asked about
  float min = 0, max = 0;    // the range on that body
  std::vector<body::BodyPart> across;  // an edge: the parts a stroke that sets it must cross
};

struct GarmentSpec {
  std::string name;  // as the command line and the API spell it
  GarmentKind kind = GarmentKind::TShirt;
  std::string description;
  std::array<float, 4> colour{0.8f, 0.8f, 0.8f, 1.0f};  // linear RGBA
};

using Parameters = std::map<std::string, float, std::less<>>;

const std::vector<GarmentSpec>& garmentLibrary();
Result<const GarmentSpec*> findGarment(std::string_view name);

// The garment's parameters on this body: defaults and ranges from its features.
std::vector<ParameterSpec> garmentParameters(const GarmentSpec& garment, const BodyLevels& body);

// The defaults with `overrides` applied; an unknown name or a value out of its range is refused.
Result<Parameters> resolveParameters(const GarmentSpec& garment, const BodyLevels& body, const Parameters& overrides);

}  // namespace scanstation::garment
