#pragma once
// A fitted garment's folder: garment.ply (its mesh, each face with the body part it covers) and
// garment.json ({"format": "scanstation-garment", "version": 1, the garment's name, colour and
// parameters, a sketched garment's outline, the body it fits, the garment it is worn over, its
// mesh's size}). Both are read
// back, for a garment to be worn over another (`dress --layer-over`).

#include <filesystem>
#include <optional>
#include <string>

#include "scanstation/garment/pattern.hpp"

namespace scanstation::garment {

struct GarmentRecord {
  std::string body;                     // the body folder (or scan) it was fitted to
  std::optional<std::string> wornOver;  // the garment beneath, if any
};

std::string garmentToJson(const Garment& garment, const GarmentRecord& record);
// A sketched garment's outline as garment.json holds it, a JSON object's text: category, tension,
// each curve (segment, role, inner, spline_tension, controls [[x, y], ...]) and the notes.
std::string sketchOutlineToJson(const SketchOutline& outline);
std::string garmentToPly(const Garment& garment);

// The garment's files, written into `dir` (which must exist; each file appears whole or not at all).
Status writeGarmentFiles(const Garment& garment, const GarmentRecord& record, const std::filesystem::path& dir);

Result<Garment> readGarment(const std::filesystem::path& dir);
// What garment.json records of where the garment was fitted: the body, the garment beneath.
Result<GarmentRecord> readGarmentRecord(const std::filesystem::path& dir);

}  // namespace scanstation::garment
