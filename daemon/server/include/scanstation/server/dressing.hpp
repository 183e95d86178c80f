#pragma once
// What the command-line tool's `dress` and the daemon's garment endpoints share beyond the scene
// meshes (body_glb.hpp): a length stroke turned into its edge's value, and the figure the
// library's defaults are shown on when no body is given.

#include <string>
#include <vector>

#include "scanstation/body/section.hpp"
#include "scanstation/garment/garment_library.hpp"

namespace scanstation::server {

// The value of `edge` (a length parameter of `spec`) that a stroke across the body sets: its
// height. Refused when the garment has no such edge, or the stroke misses the part it must cross.
Result<float> edgeFromStroke(const garment::GarmentSpec& spec, const garment::DressForm& form, const std::string& edge,
                             const std::vector<body::Point2>& stroke);

// A 1750 mm figure's levels: the library's edges as on an average body, when there is none.
garment::BodyLevels genericBodyLevels();

}  // namespace scanstation::server
