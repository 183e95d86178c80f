// Sampling a section at a level of detail, and the level of detail's TOML file
// (core/body/level_of_detail.hpp).

#include "scanstation/body/level_of_detail.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

namespace scanstation::body {
namespace {

constexpr float pi = std::numbers::pi_v<float>;
constexpr float inf = std::numeric_limits<float>::infinity();

Contour circle(float radius, int points, Point2 centre = {0, 0}) {
  Contour c;
  for (int k = 0; k < points; ++k) {
    const float a = 2 * pi * float(k) / float(points);
    c.points.push_back(centre + radius * Point2(std::cos(a), std::sin(a)));
  }
  c.bridged.assign(c.points.size(), 0);
  return c;
}

float distanceToSegment(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 ab = b - a;
  const float t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f) : 0.0f;
  return (a + t * ab - p).norm();
}

// The largest distance of a dropped point from the chord between the kept points around it.
float largestDeviation(const Contour& contour, const std::vector<std::uint32_t>& kept) {
  float worst = 0;
  const std::size_t n = contour.size();
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const std::size_t from = kept[k], to = kept[(k + 1) % kept.size()];
    for (std::size_t i = (from + 1) % n; i != to; i = (i + 1) % n)
      worst = std::max(worst, distanceToSegment(contour.points[i], contour.points[from], contour.points[to]));
  }
  return worst;
}

void expectStrictlyIncreasingIndices(const std::vector<std::uint32_t>& kept, std::size_t size) {
  for (std::size_t k = 0; k < kept.size(); ++k) {
    EXPECT_LT(kept[k], size);
    if (k > 0) {
      EXPECT_GT(kept[k], kept[k - 1]) << "kept indices must be in order, without repeats";
    }
  }
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// ---- sampleContour ---------------------------------------------------------------------------

// level_of_detail.hpp: "a point kept every sector angle phi, within the tolerance tau". On a
// contour this dense there is a point within 0.5 degrees of every multiple of phi, so a kept point
// every phi is 360 / 18 = 20 of them, whatever the tolerance.
TEST(SampleContour, DenseCircleAtEighteenDegreesKeepsTwentyPoints) {
  const Contour c = circle(100, 720);
  const std::vector<std::uint32_t> kept = sampleContour(c, PartSampling{18, 0.2f}, inf);
  EXPECT_NEAR(double(kept.size()), 20.0, 1.0) << "a point every 18 degrees round a circle";
  expectStrictlyIncreasingIndices(kept, c.size());
}

TEST(SampleContour, SmallToleranceKeepsAPointEverySectorAngle) {
  const Contour c = circle(100, 720);
  const std::vector<std::uint32_t> kept = sampleContour(c, PartSampling{18, 0.02f}, inf);
  EXPECT_NEAR(double(kept.size()), 20.0, 1.0);
  expectStrictlyIncreasingIndices(kept, c.size());
  // Neighbouring kept points are about 18 degrees apart round the centre.
  for (std::size_t k = 0; k + 1 < kept.size(); ++k) {
    const float a = std::atan2(c.points[kept[k + 1]].y(), c.points[kept[k + 1]].x()) -
                    std::atan2(c.points[kept[k]].y(), c.points[kept[k]].x());
    const float degrees = std::fmod(a * 180 / pi + 360, 360.0f);
    EXPECT_NEAR(degrees, 18, 18 * 0.05f) << "between kept points " << k << " and " << k + 1;
  }
}

TEST(SampleContour, CoarserSectorKeepsFewerPoints) {
  const Contour c = circle(100, 720);
  const auto fine = sampleContour(c, PartSampling{15, 0.2f}, inf);
  const auto coarse = sampleContour(c, PartSampling{39, 0.2f}, inf);
  EXPECT_LT(coarse.size(), fine.size());
  EXPECT_GE(coarse.size(), 8u);
  EXPECT_LE(coarse.size(), 12u);
}

TEST(SampleContour, MaxDeviationKeepsMorePointsAndBoundsTheChordError) {
  const Contour c = circle(100, 720);
  const auto thesis = sampleContour(c, PartSampling{18, 0.2f}, inf);
  const auto bounded = sampleContour(c, PartSampling{18, 0.2f}, 0.5f);
  EXPECT_GT(bounded.size(), thesis.size());
  expectStrictlyIncreasingIndices(bounded, c.size());
  EXPECT_LE(largestDeviation(c, bounded), 0.5f + 1e-3f);
  // Without the bound the thesis's sampling is well off a circle of radius 100 (sagitta ~1.2 mm).
  EXPECT_GT(largestDeviation(c, thesis), 0.5f);
}

TEST(SampleContour, MaxDeviationHoldsOnAnOffCentreEllipse) {
  Contour c;
  for (int k = 0; k < 600; ++k) {
    const float a = 2 * pi * float(k) / 600;
    c.points.emplace_back(300 + 160 * std::cos(a), -200 + 60 * std::sin(a));
  }
  c.bridged.assign(c.points.size(), 0);
  const auto kept = sampleContour(c, PartSampling{18, 0.2f}, 0.5f);
  expectStrictlyIncreasingIndices(kept, c.size());
  EXPECT_LE(largestDeviation(c, kept), 0.5f + 1e-3f);
  EXPECT_LT(kept.size(), c.size() / 4) << "still a simplification";
}

TEST(SampleContour, SplitsAreKept) {
  const Contour c = circle(100, 720);
  const std::vector<std::uint32_t> splits{100, 350, 600};
  const auto kept = sampleContour(c, PartSampling{18, 0.2f}, 0.5f, splits);
  for (std::uint32_t s : splits) EXPECT_NE(std::ranges::find(kept, s), kept.end()) << "split " << s << " dropped";
  std::vector<std::uint32_t> sorted = kept;
  std::ranges::sort(sorted);
  EXPECT_EQ(std::ranges::adjacent_find(sorted), sorted.end()) << "no index kept twice";
  EXPECT_LE(largestDeviation(c, sorted), 0.5f + 1e-3f);
}

// ---- LevelOfDetail::validate -----------------------------------------------------------------

TEST(LevelOfDetail, DefaultsAreValid) { EXPECT_TRUE(LevelOfDetail{}.validate()); }

TEST(LevelOfDetail, ValidateRejectsZeroSpacing) {
  LevelOfDetail lod;
  lod.sliceSpacingMm = 0;
  const Status s = lod.validate();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(s.error().message.find("spacing"), std::string::npos) << s.error().message;
}

TEST(LevelOfDetail, ValidateRejectsASectorOf120Degrees) {
  LevelOfDetail lod;
  lod[BodyPart::LeftLeg].sectorDegrees = 120;
  const Status s = lod.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("left_leg"), std::string::npos) << s.error().message;
}

TEST(LevelOfDetail, ValidateRejectsBadToleranceAndDeviation) {
  LevelOfDetail lod;
  lod[BodyPart::Head].tolerance = 0;
  EXPECT_FALSE(lod.validate());
  lod = {};
  lod.maxDeviationMm = 0;
  EXPECT_FALSE(lod.validate());
  lod = {};
  lod.sliceSpacingMm = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(lod.validate());
}

// ---- parseLevelOfDetail ----------------------------------------------------------------------

TEST(LevelOfDetailToml, ShippedConfigIsAccepted) {
  const std::string text = readText(SCANSTATION_SOURCE_DIR "/config/body-lod.toml");
  ASSERT_FALSE(text.empty());
  // Defaults unlike the file's values, so each value read is seen.
  LevelOfDetail defaults;
  defaults.sliceSpacingMm = 10;
  defaults.maxDeviationMm = 3;
  for (PartSampling& p : defaults.parts) p = {30, 0.5f};
  auto lod = parseLevelOfDetail(text, "body-lod.toml", defaults);
  ASSERT_TRUE(lod) << lod.error().message;
  EXPECT_FLOAT_EQ(lod->sliceSpacingMm, 5);
  EXPECT_FLOAT_EQ(lod->maxDeviationMm, 0.5f);
  EXPECT_FLOAT_EQ((*lod)[BodyPart::Head].sectorDegrees, 15);
  EXPECT_FLOAT_EQ((*lod)[BodyPart::Chest].sectorDegrees, 15);
  EXPECT_FLOAT_EQ((*lod)[BodyPart::Torso].sectorDegrees, 18);
  for (BodyPart p : {BodyPart::LeftArm, BodyPart::RightArm, BodyPart::LeftLeg, BodyPart::RightLeg})
    EXPECT_FLOAT_EQ((*lod)[p].sectorDegrees, 39) << partName(p);
  for (const PartSampling& p : lod->parts) EXPECT_FLOAT_EQ(p.tolerance, 0.2f);
}

TEST(LevelOfDetailToml, LoadReadsTheShippedConfig) {
  auto lod = loadLevelOfDetail(SCANSTATION_SOURCE_DIR "/config/body-lod.toml");
  ASSERT_TRUE(lod) << lod.error().message;
  EXPECT_FLOAT_EQ(lod->sliceSpacingMm, 5);
}

TEST(LevelOfDetailToml, KeysLeftOutKeepTheDefaults) {
  LevelOfDetail defaults;
  defaults.maxDeviationMm = 2;
  auto lod = parseLevelOfDetail("slice_spacing_mm = 8\n[parts.torso]\ntolerance = 0.3\n", "lod.toml", defaults);
  ASSERT_TRUE(lod) << lod.error().message;
  EXPECT_FLOAT_EQ(lod->sliceSpacingMm, 8);
  EXPECT_FLOAT_EQ(lod->maxDeviationMm, 2);
  EXPECT_FLOAT_EQ((*lod)[BodyPart::Torso].tolerance, 0.3f);
  EXPECT_FLOAT_EQ((*lod)[BodyPart::Torso].sectorDegrees, 18);
  EXPECT_FLOAT_EQ((*lod)[BodyPart::Head].sectorDegrees, 15);
}

TEST(LevelOfDetailToml, UnknownKeyIsRefusedWithItsLine) {
  auto lod = parseLevelOfDetail("slice_spacing_mm = 5\n\nslice_thickness = 3\n", "lod.toml");
  ASSERT_FALSE(lod);
  EXPECT_EQ(lod.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(lod.error().message.find("lod.toml:3"), std::string::npos) << lod.error().message;
  EXPECT_NE(lod.error().message.find("slice_thickness"), std::string::npos) << lod.error().message;
}

TEST(LevelOfDetailToml, UnknownPartKeyIsRefusedWithItsLine) {
  auto lod = parseLevelOfDetail("[parts.head]\nsector_degrees = 15\nsector = 3\n", "lod.toml");
  ASSERT_FALSE(lod);
  EXPECT_NE(lod.error().message.find("lod.toml:3"), std::string::npos) << lod.error().message;
  EXPECT_NE(lod.error().message.find("parts.head.sector"), std::string::npos) << lod.error().message;
}

TEST(LevelOfDetailToml, UnknownPartIsRefused) {
  auto lod = parseLevelOfDetail("[parts.tail]\nsector_degrees = 15\n", "lod.toml");
  ASSERT_FALSE(lod);
  EXPECT_NE(lod.error().message.find("tail"), std::string::npos) << lod.error().message;
  EXPECT_NE(lod.error().message.find("lod.toml"), std::string::npos) << lod.error().message;
}

TEST(LevelOfDetailToml, StringValueIsRefused) {
  auto lod = parseLevelOfDetail("max_deviation_mm = \"half a millimetre\"\n", "lod.toml");
  ASSERT_FALSE(lod);
  EXPECT_NE(lod.error().message.find("max_deviation_mm"), std::string::npos) << lod.error().message;
  EXPECT_NE(lod.error().message.find("lod.toml:1"), std::string::npos) << lod.error().message;
  auto part = parseLevelOfDetail("[parts.left_arm]\ntolerance = \"0.2\"\n", "lod.toml");
  ASSERT_FALSE(part);
  EXPECT_NE(part.error().message.find("parts.left_arm.tolerance"), std::string::npos) << part.error().message;
}

TEST(LevelOfDetailToml, OutOfRangeValueIsRefused) {
  auto lod = parseLevelOfDetail("[parts.right_leg]\nsector_degrees = 120\n", "lod.toml");
  ASSERT_FALSE(lod);
  EXPECT_NE(lod.error().message.find("lod.toml"), std::string::npos) << lod.error().message;
  EXPECT_NE(lod.error().message.find("right_leg"), std::string::npos) << lod.error().message;
}

TEST(LevelOfDetailToml, MalformedTomlIsRefusedWithItsLine) {
  auto lod = parseLevelOfDetail("slice_spacing_mm = 5\nmax_deviation_mm = = 2\n", "lod.toml");
  ASSERT_FALSE(lod);
  EXPECT_NE(lod.error().message.find("lod.toml:2"), std::string::npos) << lod.error().message;
}

TEST(LevelOfDetailToml, MissingFileIsAnError) {
  auto lod = loadLevelOfDetail("/nonexistent/scanstation/body-lod.toml");
  EXPECT_FALSE(lod);
}

}  // namespace
}  // namespace scanstation::body
