#pragma once
// A body folder read back (what `scanstation body` writes): the labelled surface (body.ply), the
// key levels and landmarks (semantic.json) and the measurements (measurements.json) -- what the
// garments are fitted by. Each file's format and version are checked, and every problem is named
// with its file and field ("DIR/semantic.json: levels.crotch: must be a number").

#include <filesystem>
#include <string_view>

#include "scanstation/body/body_surface.hpp"
#include "scanstation/body/measurements.hpp"

namespace scanstation::body {

struct KeyLevels {
  float floor = 0, crotch = 0, neck = 0, crown = 0;
  std::array<float, 2> armpit{};  // left, right
};
KeyLevels keyLevelsOf(const Segmentation& segmentation);

struct StoredBody {
  BodySurface surface;  // each vertex has the part of the first face that uses it
  KeyLevels levels;
  Measurements measurements;  // stature, girths, landmarks (lengths and skeleton are not read)
};

Result<StoredBody> readSemanticBody(const std::filesystem::path& dir);

// A mesh with a body part per face as binary PLY (body.ply: kind "scanstation-body"; a garment's:
// "scanstation-garment"), and its bytes read back; `source` names them in messages.
std::string labelledMeshToPly(const TriangleMesh& mesh, const std::vector<BodyPart>& faceParts, std::string_view kind);
Result<BodySurface> parseLabelledMeshPly(std::string_view bytes, std::string_view source, std::string_view kind);

}  // namespace scanstation::body
