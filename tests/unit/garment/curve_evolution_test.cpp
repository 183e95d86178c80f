// The discrete curve evolution of thesis 6.4 on rings of known shape: a circle's normals point out
// and its curvature is 1/r; a hollow is filled as far as the tension says, and never moved inward;
// a wavefront at constant speed grows a circle to the larger circle.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scanstation/garment/curve_evolution.hpp"

namespace scanstation::garment {
namespace {

using body::Point2;

Ring circle(float r, int n, Point2 centre = {0, 0}) {
  Ring ring;
  for (int i = 0; i < n; ++i) {
    const float a = 2 * std::numbers::pi_v<float> * float(i) / float(n);
    ring.push_back(centre + r * Point2(std::cos(a), std::sin(a)));
  }
  return ring;
}

// A circle with a dent pressed into it: the points within 30 degrees of +x pushed in by `depth`.
Ring dented(float r, int n, float depth) {
  Ring ring = circle(r, n);
  for (Point2& p : ring) {
    const float a = std::atan2(p.y(), p.x());
    if (std::abs(a) < 0.52f) p *= (r - depth * std::cos(a * 3)) / r;
  }
  return ring;
}

float minimumCurvature(const Ring& ring) {
  const std::vector<float> k = signedCurvatures(ring);
  return *std::ranges::min_element(k);
}

TEST(CurveEvolution, ACirclesNormalsPointOutAndItsCurvatureIsOneOverItsRadius) {
  const Ring ring = circle(150, 90);
  const std::vector<Point2> n = curveNormals(ring);
  const std::vector<float> k = signedCurvatures(ring);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    EXPECT_NEAR(n[i].dot(ring[i].normalized()), 1.0f, 1e-4f);
    EXPECT_NEAR(k[i], 1.0f / 150, 0.01f / 150);
  }
  EXPECT_NEAR(curveEnergy(k), 90.0f / (150 * 150), 0.02f * 90 / (150 * 150));
}

TEST(CurveEvolution, AClockwiseRingIsConcaveEverywhere) {
  Ring ring = circle(100, 60);
  std::ranges::reverse(ring);
  for (float k : signedCurvatures(ring)) EXPECT_LT(k, 0);
}

TEST(CurveEvolution, FullTensionFillsAHollowAndNoTensionLeavesIt) {
  const Ring ring = dented(150, 120, 40);
  ASSERT_LT(minimumCurvature(ring), -0.02f);
  const Ring taut = fillHollows(ring, {1.0f});
  EXPECT_GT(minimumCurvature(taut), -1e-3f);
  const Ring loose = fillHollows(ring, {0.0f});
  for (std::size_t i = 0; i < ring.size(); ++i) EXPECT_EQ(loose[i], ring[i]);
  // Between the two, a shallower hollow is left; and no point ever moves inward.
  const Ring half = fillHollows(ring, {0.5f});
  EXPECT_GT(minimumCurvature(half), -ShapeTension{0.5f}.curvatureThreshold() - 1e-3f);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    EXPECT_GE(taut[i].norm(), ring[i].norm() - 1e-3f);
    EXPECT_GE(half[i].norm(), ring[i].norm() - 1e-3f);
  }
}

TEST(CurveEvolution, AWavefrontAtConstantSpeedGrowsACircleToTheLargerCircle) {
  const Ring grown = growRing(circle(100, 72, {20, -30}), [](const Point2&, const Point2&) { return 60.0f; }, 4);
  for (const Point2& p : grown) EXPECT_NEAR((p - Point2(20, -30)).norm(), 160.0f, 0.5f);
  // Each point travels its own distance: nothing where it is given none.
  const Ring start = circle(100, 72);
  const Ring half = growRing(start, [](const Point2& p, const Point2&) { return p.x() > 0 ? 30.0f : 0.0f; }, 4);
  for (std::size_t i = 0; i < start.size(); ++i)
    if (std::abs(start[i].x()) > 20) {
      EXPECT_NEAR(half[i].norm(), start[i].x() > 0 ? 130.0f : 100.0f, 1.5f) << "point " << i;
    }
}

}  // namespace
}  // namespace scanstation::garment
