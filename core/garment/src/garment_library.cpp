#include "scanstation/garment/garment_library.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace scanstation::garment {

const std::vector<GarmentSpec>& garmentLibrary() {
  static const std::vector<GarmentSpec> library{
      {"t_shirt", GarmentKind::TShirt, "T-shirt: an offset of the chest, torso and upper arms, from the neckline to the hem, short sleeves",
       {0.16f, 0.32f, 0.62f, 1}},
      {"long_sleeved_top", GarmentKind::LongSleevedTop, "long-sleeved top: the T-shirt with sleeves to the wrists", {0.55f, 0.12f, 0.14f, 1}},
      {"tight_trousers", GarmentKind::TightTrousers, "tight trousers: an offset of the hips and both legs, from the waist to the ankles",
       {0.06f, 0.06f, 0.10f, 1}},
      {"loose_trousers", GarmentKind::LooseTrousers,
       "loose trousers: an offset of the hips, and legs swept along the leg skeleton from a section below the crotch",
       {0.30f, 0.24f, 0.14f, 1}},
      {"shorts", GarmentKind::Shorts, "shorts: the loose trousers cut above the knee", {0.10f, 0.35f, 0.25f, 1}},
  };
  return library;
}

Result<const GarmentSpec*> findGarment(std::string_view name) {
  for (const GarmentSpec& g : garmentLibrary())
    if (g.name == name) return &g;
  std::string names;
  for (const GarmentSpec& g : garmentLibrary()) names += (names.empty() ? "" : ", ") + g.name;
  return fail(ErrorCode::InvalidInput, fmt::format("unknown garment '{}' (the library has {})", name, names));
}

namespace {

bool isTop(GarmentKind kind) { return kind == GarmentKind::TShirt || kind == GarmentKind::LongSleevedTop; }

ParameterSpec ease(std::string name, std::string what, float value, float max) {
  return {std::move(name), ParameterKind::Ease, "mm", std::move(what), value, 0, max, {}};
}

ParameterSpec edge(std::string name, std::string what, float value, float min, float max, std::vector<body::BodyPart> across) {
  return {std::move(name), ParameterKind::Edge, "mm", std::move(what), std::clamp(value, min, max), min, max, std::move(across)};
}

using body::BodyPart;
const std::vector<BodyPart> trunk{BodyPart::Torso, BodyPart::Chest}, arms{BodyPart::LeftArm, BodyPart::RightArm},
    legs{BodyPart::LeftLeg, BodyPart::RightLeg};

}  // namespace

std::vector<ParameterSpec> garmentParameters(const GarmentSpec& garment, const BodyLevels& b) {
  const float H = b.stature;
  std::vector<ParameterSpec> out;
  if (isTop(garment.kind)) {
    const bool longSleeves = garment.kind == GarmentKind::LongSleevedTop;
    out.push_back(ease("ease", "distance from the chest and torso to the garment", 20, 100));
    out.push_back(ease("sleeve_ease", "distance from the arm to the sleeve", 15, 80));
    out.push_back(edge("hem", "height of the hem above the floor; default at the hips (crotch + 0.06 H), from the crotch to 0.12 H below the armpit",
                       b.crotch + 0.06f * H, b.crotch + 0.01f * H, b.armpit - 0.12f * H, trunk));
    out.push_back(edge("sleeve",
                       longSleeves ? "height of the sleeves' ends; default just above the wrists, up to 0.02 H below the armpit"
                                   : "height of the sleeves' ends; default 0.09 H below the armpit, from the wrists to 0.02 H below the armpit",
                       longSleeves ? b.wrist + 0.015f * H : b.armpit - 0.09f * H, b.wrist + 0.01f * H, b.armpit - 0.02f * H, arms));
    out.push_back(edge("neckline", "height of the neckline; default 0.01 H below the neck, down to 0.03 H above the armpit",
                       b.neck - 0.01f * H, b.armpit + 0.03f * H, b.neck, trunk));
  } else {
    const bool tight = garment.kind == GarmentKind::TightTrousers;
    out.push_back(ease("ease", tight ? "distance from the hips and legs to the garment" : "distance from the hips to the garment", tight ? 8 : 15, 60));
    if (!tight) out.push_back(ease("leg_ease", "distance from the thigh's section below the crotch to the leg swept down from it", 12, 80));
    out.push_back(edge("waist", "height of the waistband; default at the waist, from 0.04 H above the crotch to 0.1 H below the armpit", b.waist,
                       b.crotch + 0.04f * H, b.armpit - 0.1f * H, trunk));
    out.push_back(edge("leg_hem",
                       garment.kind == GarmentKind::Shorts ? "height of the leg hems; default 0.12 H below the crotch, from 0.02 H above the floor to 0.04 H below the crotch"
                                                           : "height of the leg hems; default just above the ankles, up to 0.04 H below the crotch",
                       garment.kind == GarmentKind::Shorts ? b.crotch - 0.12f * H : b.ankle + 0.01f * H, b.floor + 0.02f * H, b.crotch - 0.04f * H,
                       legs));
  }
  out.push_back({"density", ParameterKind::Density, "levels", "mesh density: Loop subdivision levels over the coarse pattern (each 4 times the triangles)", 1, 0, 3, {}});
  return out;
}

Result<Parameters> resolveParameters(const GarmentSpec& garment, const BodyLevels& body, const Parameters& overrides) {
  const std::vector<ParameterSpec> specs = garmentParameters(garment, body);
  Parameters out;
  for (const ParameterSpec& p : specs) out[p.name] = p.value;
  for (const auto& [name, value] : overrides) {
    const auto spec = std::ranges::find(specs, name, &ParameterSpec::name);
    if (spec == specs.end()) {
      std::string names;
      for (const ParameterSpec& p : specs) names += (names.empty() ? "" : ", ") + p.name;
      return fail(ErrorCode::InvalidInput, fmt::format("{} has no parameter '{}' (it has {})", garment.name, name, names));
    }
    if (!(value >= spec->min && value <= spec->max))
      return fail(ErrorCode::InvalidInput, fmt::format("{} {} = {:.1f} {} is out of range on this body ({:.1f} to {:.1f} {})", garment.name, name,
                                                       value, spec->unit, spec->min, spec->max, spec->unit));
    if (spec->kind == ParameterKind::Density && value != float(int(value)))
      return fail(ErrorCode::InvalidInput, fmt::format("{} density = {} must be a whole number of levels", garment.name, value));
    out[name] = value;
  }
  return out;
}

}  // namespace scanstation::garment
