#include "scanstation/server/dressing.hpp"

#include <algorithm>

#include "scanstation/garment/length_stroke.hpp"

namespace scanstation::server {

Result<float> edgeFromStroke(const garment::GarmentSpec& spec, const garment::DressForm& form, const std::string& edge,
                             const std::vector<body::Point2>& stroke) {
  const auto specs = garment::garmentParameters(spec, form.levels());
  const auto found = std::ranges::find(specs, edge, &garment::ParameterSpec::name);
  if (found == specs.end() || found->kind != garment::ParameterKind::Edge)
    return fail(ErrorCode::InvalidInput, spec.name + " has no edge '" + edge + "'");
  return garment::strokeHeight(stroke, form, found->across);
}

garment::BodyLevels genericBodyLevels() { return {0, 1750, 840, 1090, 1290, 1325, 1515, 1090, 90, {1325, 1325}}; }

}  // namespace scanstation::server
