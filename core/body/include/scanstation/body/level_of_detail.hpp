#pragma once
// Sampling a section at a level of detail (thesis 5.3.3, 5.3.4). Each contour is walked round
// its centroid and a point kept every sector angle phi, within the tolerance tau of eq. 5-9
// (|1 - A / phi| < tau). Shoulder sections, which are not star-shaped, are first split at four
// feature points -- where the armpits' vertical lines cross them -- into three parts, each walked
// round its own centroid (the three-centroid scheme). The thesis's angles alone leave a thigh as
// a nonagon, 5 mm off the surface; `maxDeviationMm` also keeps a point wherever the dropped ones
// would lie farther than it from the chord, so the defaults keep the thesis's sampling where the
// surface is flat and stay true to it where it curves. Set it to infinity for the thesis's own.

#include <array>
#include <filesystem>
#include <string_view>
#include <limits>
#include <vector>

#include "scanstation/body/segmentation.hpp"

namespace scanstation::body {

struct PartSampling {
  float sectorDegrees = 18;  // phi
  float tolerance = 0.2f;    // tau
};

struct LevelOfDetail {
  float sliceSpacingMm = 5;
  std::array<PartSampling, bodyPartCount> parts{{
      {15, 0.2f},  // head
      {15, 0.2f},  // chest
      {18, 0.2f},  // torso
      {39, 0.2f},  // left arm
      {39, 0.2f},  // right arm
      {39, 0.2f},  // left leg
      {39, 0.2f},  // right leg
  }};
  float maxDeviationMm = 0.5f;

  PartSampling& operator[](BodyPart part) { return parts[std::size_t(part)]; }
  const PartSampling& operator[](BodyPart part) const { return parts[std::size_t(part)]; }
  Status validate() const;
};

// The kept points of `contour`, as indices into it, in order. `splits` are indices that must be
// kept and that divide the contour into parts sampled round their own centroids (empty: one part).
std::vector<std::uint32_t> sampleContour(const Contour& contour, const PartSampling& sampling, float maxDeviation,
                                         const std::vector<std::uint32_t>& splits = {});

}  // namespace scanstation::body

namespace scanstation::body {

// A level of detail from TOML (config/body-lod.toml documents the keys): top-level
// `slice_spacing_mm`, `max_deviation_mm`, and `[parts.<part>]` tables with `sector_degrees` and
// `tolerance`. Keys left out keep `defaults`; unknown keys and bad values are refused with
// "SOURCE:LINE: key: what is wrong".
Result<LevelOfDetail> parseLevelOfDetail(std::string_view toml, std::string_view source, const LevelOfDetail& defaults = {});
Result<LevelOfDetail> loadLevelOfDetail(const std::filesystem::path& path, const LevelOfDetail& defaults = {});

}  // namespace scanstation::body
