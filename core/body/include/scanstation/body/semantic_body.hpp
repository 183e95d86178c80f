#pragma once
// The semantic body, end to end: sections -> stack -> segmentation -> measurements -> surface,
// and its documents (measurements.json, semantic.json) and labelled mesh (body.ply).

#include <filesystem>
#include <string>

#include "scanstation/body/body_surface.hpp"
#include "scanstation/body/measurements.hpp"

namespace scanstation::body {

struct BodyOptions {
  LevelOfDetail lod;
  unsigned threads = 0;  // 0: one per core
};

struct BodyTimes {
  double sliceMs = 0, segmentMs = 0, measureMs = 0, surfaceMs = 0, totalMs = 0;
};

struct SemanticBody {
  SliceStack stack;
  Segmentation segmentation;
  Measurements measurements;
  BodySurface surface;
  LevelOfDetail lod;
  BodyTimes times;
};

Result<SemanticBody> buildSemanticBody(const SurfaceSections& surface, const BodyOptions& options);

// measurements.json: {"format": "scanstation-measurements", "version": 1, "units": "mm", ...}
std::string measurementsToJson(const Measurements& measurements);
// semantic.json: the parts, the key levels, the landmarks, the skeleton and the LOD used.
std::string semanticToJson(const SemanticBody& body);
// body.ply: binary PLY, each face with its part (uchar, the BodyPart order, named in comments).
std::string bodyToPly(const BodySurface& surface);

// Writes DIR/body.ply, DIR/semantic.json, DIR/measurements.json; DIR appears complete or not at all.
Status writeSemanticBody(const SemanticBody& body, const std::filesystem::path& dir);

}  // namespace scanstation::body
