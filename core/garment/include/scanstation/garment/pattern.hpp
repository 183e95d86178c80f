#pragma once
// A library garment's coarse pattern on a body (thesis 4.2): at levels every 20 mm between its
// edges, and at each edge exactly, the body's sections of the parts it covers, each grown into a
// ring by the ease (eq. 4-1, about the section's own hull); loose trouser legs are one template
// ring, taken below the crotch, swept down the leg's skeleton of section centroids (eq. 4-2).
// Rings of one level that the ease made overlap are moved apart (a sleeve away from the shirt's
// side), and the levels are woven into one surface whose only boundaries are the garment's
// openings: neckline, sleeve ends and hem; waistband and leg hems.

#include <array>
#include <optional>
#include <string>

#include "scanstation/garment/garment_library.hpp"
#include "scanstation/garment/sketch_outline.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::garment {

struct Garment {
  std::string name;  // the library's
  Parameters parameters;
  std::array<float, 4> colour{0.8f, 0.8f, 0.8f, 1.0f};
  TriangleMesh mesh;
  std::vector<body::BodyPart> faceParts;  // per triangle: the body part it covers (a sleeve: the arm's)
  // Per vertex: on a ring at a level the garment hangs from (a top: the bust), which refinement
  // keeps in place so that smoothing and subdivision do not take in the girth there.
  std::vector<std::uint8_t> hanging;
  std::optional<SketchOutline> sketch;  // a sketched garment's outline, which edits change
};

// `parameters` as resolveParameters gives them (every one present and in range).
Result<Garment> makePattern(const DressForm& form, const GarmentSpec& spec, const Parameters& parameters);

// Whether the garment covers a body part at height y (a shirt's sleeves: the arms above the
// sleeves' ends), and so which of the body surface's vertices it covers.
bool coversPart(const GarmentSpec& spec, const Parameters& parameters, body::BodyPart part, float y);
std::vector<std::uint8_t> coveredVertices(const DressForm& form, const GarmentSpec& spec, const Parameters& parameters);

}  // namespace scanstation::garment
