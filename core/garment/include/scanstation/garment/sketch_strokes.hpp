#pragma once
// A front-view sketch of a garment drawn around a body, as the pen left it: strokes of points in
// body millimetres (x to the viewer's right, y up), each point maybe with its time and pen
// pressure. The document ("scanstation-strokes", version 1) is checked here so that whatever
// builds a garment from it can trust its shape: finite points in range, one time and one pressure
// per point where given, times in order, pressures in [0, 1], and a bounded size.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/body/section.hpp"
#include "scanstation/common/error.hpp"

namespace scanstation::garment {

enum class SketchCategory : std::uint8_t { Coat, Skirt, Dress, Top };

std::string_view categoryName(SketchCategory category);
Result<SketchCategory> categoryFromName(std::string_view name);

struct Stroke {
  std::vector<body::Point2> points;
  std::vector<float> times;      // empty, or one per point (ms, non-decreasing)
  std::vector<float> pressures;  // empty, or one per point, in [0, 1]
};

struct Sketch {
  SketchCategory category = SketchCategory::Top;
  std::vector<Stroke> strokes;
};

// Bounds on a document, so a runaway pen or a hostile file cannot make the builder's work unbounded.
inline constexpr std::size_t maxSketchPoints = 200000;  // all strokes together
inline constexpr std::size_t maxSketchStrokes = 1000;
inline constexpr float maxSketchCoordinateMm = 10000;

// Reads a strokes document. Errors name where in it ("strokes[2].points[5]: ..."); the caller adds
// the file's name with Error::context. A stroke of a single point is kept: what a dot means is the
// garment builder's to decide.
Result<Sketch> parseSketch(std::string_view text);

// The document parseSketch reads back to an equal Sketch, every float included (for a sketch
// that parseSketch would accept: finite, in range).
std::string sketchToJson(const Sketch& sketch);

}  // namespace scanstation::garment
