// Polygon geometry of sections and the section plane's frame (core/body/section.hpp).

#include "scanstation/body/section.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace scanstation::body {
namespace {

using Eigen::Vector3f;

std::vector<Point2> square10() { return {{0, 0}, {10, 0}, {10, 10}, {0, 10}}; }

// An L of outer size 20 x 20 with a 10 x 10 notch cut from its top right, counter-clockwise.
std::vector<Point2> lShape() { return {{0, 0}, {20, 0}, {20, 10}, {10, 10}, {10, 20}, {0, 20}}; }

// A five-pointed star, counter-clockwise: outer radius 50, inner 20.
std::vector<Point2> star() {
  std::vector<Point2> points;
  for (int k = 0; k < 10; ++k) {
    const double angle = std::numbers::pi / 2 + k * std::numbers::pi / 5;
    const double r = k % 2 == 0 ? 50 : 20;
    points.emplace_back(float(r * std::cos(angle)), float(r * std::sin(angle)));
  }
  return points;
}

// ---- area, perimeter, centroid -----------------------------------------------------------

TEST(Section, SquareHasItsAreaAndPerimeter) {
  EXPECT_FLOAT_EQ(signedArea(square10()), 100);
  EXPECT_FLOAT_EQ(perimeter(square10()), 40);
}

TEST(Section, ClockwiseSquareHasNegativeArea) {
  std::vector<Point2> clockwise = square10();
  std::ranges::reverse(clockwise);
  EXPECT_FLOAT_EQ(signedArea(clockwise), -100);
  EXPECT_FLOAT_EQ(perimeter(clockwise), 40);
}

TEST(Section, LShapeHasItsAreaPerimeterAndCentroid) {
  EXPECT_FLOAT_EQ(signedArea(lShape()), 300);
  EXPECT_FLOAT_EQ(perimeter(lShape()), 80);
  // Three 10 x 10 squares centred at (5, 5), (15, 5), (5, 15).
  const Point2 c = areaCentroid(lShape());
  EXPECT_NEAR(c.x(), 25.0f / 3, 1e-4);
  EXPECT_NEAR(c.y(), 25.0f / 3, 1e-4);
}

TEST(Section, CentroidFarFromTheOriginKeepsItsPrecision) {
  std::vector<Point2> far = square10();
  for (Point2& p : far) p += Point2(1e5f, -2e5f);
  const Point2 c = areaCentroid(far);
  EXPECT_NEAR(c.x(), 1e5f + 5, 0.02);
  EXPECT_NEAR(c.y(), -2e5f + 5, 0.02);
}

// ---- convex hull and tape length ---------------------------------------------------------

TEST(Section, ConvexHullOfLShapeDropsTheNotchCorner) {
  const std::vector<Point2> hull = convexHull(lShape());
  ASSERT_EQ(hull.size(), 5u);
  EXPECT_GT(signedArea(hull), 0) << "the hull is counter-clockwise";
  for (const Point2& p : hull) EXPECT_FALSE(p.isApprox(Point2(10, 10))) << "the reflex corner is not on the hull";
  EXPECT_FLOAT_EQ(signedArea(hull), 350);
}

TEST(Section, TapeLengthOfLShapeIsTheHullPerimeter) {
  const float hullPerimeter = 20 + 10 + std::sqrt(200.0f) + 10 + 20;
  EXPECT_NEAR(tapeLength(lShape()), hullPerimeter, 1e-3);
  EXPECT_NEAR(tapeLength(lShape()), perimeter(convexHull(lShape())), 1e-4);
  EXPECT_LT(tapeLength(lShape()), perimeter(lShape()) - 5);
}

TEST(Section, TapeLengthOfStarIsThePentagonAroundItsTips) {
  const std::vector<Point2> hull = convexHull(star());
  ASSERT_EQ(hull.size(), 5u);  // the five tips only
  for (const Point2& p : hull) EXPECT_NEAR(p.norm(), 50, 1e-3);
  const float pentagon = 5 * 2 * 50 * std::sin(float(std::numbers::pi) / 5);
  EXPECT_NEAR(tapeLength(star()), pentagon, 1e-2);
  EXPECT_NEAR(tapeLength(star()), perimeter(hull), 1e-4);
  EXPECT_LT(tapeLength(star()), 0.9f * perimeter(star()));
}

TEST(Section, ConvexHullIgnoresRepeatsAndCollinearPoints) {
  const std::vector<Point2> points{{0, 0}, {5, 0}, {10, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 5}, {5, 5}};
  const std::vector<Point2> hull = convexHull(points);
  EXPECT_EQ(hull.size(), 4u);
  EXPECT_FLOAT_EQ(perimeter(hull), 40);
  EXPECT_FLOAT_EQ(tapeLength(points), 40);
}

TEST(Section, TapeLengthOfConvexPolygonIsItsPerimeter) {
  std::vector<Point2> circle;
  for (int k = 0; k < 90; ++k) {
    const float a = float(2 * std::numbers::pi * k / 90);
    circle.emplace_back(30 * std::cos(a), 30 * std::sin(a));
  }
  EXPECT_NEAR(tapeLength(circle), perimeter(circle), 1e-3);
}

// ---- containment and distance ------------------------------------------------------------

// A 100 mm circle whose last quarter was bridged by a curve that overshoots, cutting back across
// the data as a small loop the wrong way round (a figure eight).
Contour circleWithOvershootingBridge() {
  Contour c;
  for (int k = 0; k < 72; ++k) {
    const float a = 2 * std::numbers::pi_v<float> * float(k) / 96;  // 0 to 270 degrees: the data
    c.points.emplace_back(50 * std::cos(a), 50 * std::sin(a));
    c.bridged.push_back(0);
  }
  // The bridge from (0, -50) back to (50, 0): out past the start, then back in across the first
  // data segment, making a clockwise lobe below the x axis.
  const std::vector<Point2> bridge{{15, -48}, {30, -40}, {42, -28}, {52, -15}, {60, -4}, {62, 6}, {55, 8}, {48, 4}};
  for (const Point2& q : bridge) {
    c.points.push_back(q);
    c.bridged.push_back(1);
  }
  return c;
}

TEST(Section, SelfCrossingBridgeIsCutAwayLeavingTheLargerLoop) {
  Contour c = circleWithOvershootingBridge();
  const float before = signedArea(c.points);
  removeSelfCrossings(c);
  ASSERT_GE(c.size(), 3u);
  EXPECT_EQ(c.points.size(), c.bridged.size());
  EXPECT_GT(signedArea(c.points), 0.7f * std::numbers::pi_v<float> * 50 * 50);
  EXPECT_LT(c.size(), 80u) << "the crossing lobe is gone";
  EXPECT_NE(signedArea(c.points), before);
  // Simple now: no two non-adjacent segments cross.
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 2; j < c.size(); ++j) {
      if (i == 0 && j == c.size() - 1) continue;
      const Point2 p0 = c.points[i], p1 = c.points[i + 1], q0 = c.points[j], q1 = c.points[(j + 1) % c.size()];
      auto side = [](Point2 a, Point2 b, Point2 q) { return (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x(); };
      const bool crosses = side(p0, p1, q0) * side(p0, p1, q1) < 0 && side(q0, q1, p0) * side(q0, q1, p1) < 0;
      EXPECT_FALSE(crosses) << "segments " << i << " and " << j;
    }
}

TEST(Section, SimpleContourIsLeftAsItIs) {
  Contour c;
  c.points = lShape();
  c.bridged.assign(c.points.size(), 1);
  const std::vector<Point2> before = c.points;
  removeSelfCrossings(c);
  EXPECT_EQ(c.points, before);
}

TEST(Section, ContainsTellsInsideFromOutside) {
  EXPECT_TRUE(contains(square10(), {5, 5}));
  EXPECT_TRUE(contains(square10(), {0.1f, 9.9f}));
  EXPECT_FALSE(contains(square10(), {-1, 5}));
  EXPECT_FALSE(contains(square10(), {5, 11}));
  EXPECT_TRUE(contains(lShape(), {5, 15}));
  EXPECT_TRUE(contains(lShape(), {15, 5}));
  EXPECT_FALSE(contains(lShape(), {15, 15})) << "the notch is outside";
  EXPECT_TRUE(contains(star(), {0, 0}));
  EXPECT_TRUE(contains(star(), {0, 45}));   // in the top tip
  EXPECT_FALSE(contains(star(), {0, -30})); // between the two bottom tips
}

TEST(Section, ContainsDoesNotDependOnOrientation) {
  std::vector<Point2> clockwise = lShape();
  std::ranges::reverse(clockwise);
  EXPECT_TRUE(contains(clockwise, {5, 15}));
  EXPECT_FALSE(contains(clockwise, {15, 15}));
}

TEST(Section, DistanceToPolygonMeasuresToTheNearestEdge) {
  EXPECT_FLOAT_EQ(distanceToPolygon(square10(), {5, 5}), 5);      // inside: to the boundary
  EXPECT_FLOAT_EQ(distanceToPolygon(square10(), {5, -3}), 3);     // below an edge
  EXPECT_FLOAT_EQ(distanceToPolygon(square10(), {13, 14}), 5);    // off a corner: 3-4-5
  EXPECT_FLOAT_EQ(distanceToPolygon(square10(), {10, 4}), 0);     // on an edge
  EXPECT_FLOAT_EQ(distanceToPolygon(lShape(), {15, 15}), 5);      // in the notch
  EXPECT_FLOAT_EQ(distanceToPolygon(lShape(), {12, 12}), 2);
}

TEST(Section, BoundsAndOverlap) {
  const Box2 box = bounds(lShape());
  EXPECT_TRUE(box.min.isApprox(Point2(0, 0)));
  EXPECT_TRUE(box.max.isApprox(Point2(20, 20)));
  const Box2 right{{25, 0}, {30, 5}};
  EXPECT_FALSE(box.overlaps(right));
  EXPECT_FALSE(right.overlaps(box));
  EXPECT_TRUE(box.overlaps(right, 6));
  EXPECT_TRUE(box.overlaps(Box2{{19, 19}, {40, 40}}));
}

TEST(Section, ContourCountsItsBridgedPoints) {
  Contour contour;
  contour.points = square10();
  contour.bridged = {0, 1, 0, 0};
  EXPECT_TRUE(contour.anyBridged());
  EXPECT_FLOAT_EQ(contour.bridgedFraction(), 0.25f);
  contour.bridged = {0, 0, 0, 0};
  EXPECT_FALSE(contour.anyBridged());
  EXPECT_FLOAT_EQ(contour.bridgedFraction(), 0);
}

// ---- the section plane -------------------------------------------------------------------

void expectOrthonormalFrame(const SectionPlane& plane) {
  EXPECT_NEAR(plane.normal.norm(), 1, 1e-5);
  EXPECT_NEAR(plane.u.norm(), 1, 1e-5);
  EXPECT_NEAR(plane.v.norm(), 1, 1e-5);
  EXPECT_NEAR(plane.u.dot(plane.v), 0, 1e-5);
  EXPECT_NEAR(plane.u.dot(plane.normal), 0, 1e-5);
  EXPECT_NEAR(plane.v.dot(plane.normal), 0, 1e-5);
  EXPECT_LT((plane.u.cross(plane.v) - plane.normal).norm(), 1e-5) << "u x v must be the normal";
}

TEST(SectionPlane, ThroughGivesARightHandedOrthonormalFrame) {
  const Vector3f origin(12, 900, -40);
  for (const Vector3f& n : {Vector3f(0, 1, 0), Vector3f(0, -1, 0), Vector3f(1, 0, 0), Vector3f(0, 0, 1),
                            Vector3f(0, 0, -1), Vector3f(0.3f, 0.9f, 0.1f), Vector3f(-2, 1, 3), Vector3f(0.01f, 0, 1),
                            Vector3f(1, -1, -1)}) {
    SCOPED_TRACE(::testing::Message() << "normal " << n.transpose());
    const SectionPlane plane = SectionPlane::through(origin, n);
    expectOrthonormalFrame(plane);
    EXPECT_LT((plane.normal - n.normalized()).norm(), 1e-5) << "the normal is the given one, normalised";
    EXPECT_EQ(plane.origin, origin);
  }
}

TEST(SectionPlane, ThroughIsDeterministic) {
  const SectionPlane a = SectionPlane::through({1, 2, 3}, {0.2f, 0.7f, -0.3f});
  const SectionPlane b = SectionPlane::through({1, 2, 3}, {0.2f, 0.7f, -0.3f});
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.v, b.v);
}

TEST(SectionPlane, ProjectAndToWorldRoundTrip) {
  const SectionPlane plane = SectionPlane::through({100, 1200, 30}, {0.4f, 0.8f, -0.2f});
  for (const Point2& q : {Point2(0, 0), Point2(35, -12), Point2(-250, 400)}) {
    const Vector3f p = plane.toWorld(q);
    EXPECT_NEAR(plane.height(p), 0, 1e-3) << "toWorld lands on the plane";
    EXPECT_LT((plane.project(p) - q).norm(), 1e-3);
  }
  // A point off the plane projects to its foot, and the height is its signed distance.
  const Vector3f p(140, 1150, 75);
  const Vector3f foot = plane.toWorld(plane.project(p));
  EXPECT_LT((foot + plane.height(p) * plane.normal - p).norm(), 1e-3);
  EXPECT_NEAR(plane.height(plane.origin + 7 * plane.normal), 7, 1e-4);
}

TEST(SectionPlane, HorizontalMapsXYZToZX) {
  const SectionPlane plane = SectionPlane::horizontal(850);
  expectOrthonormalFrame(plane);
  EXPECT_EQ(plane.normal, Vector3f(0, 1, 0));
  const Point2 q = plane.project({30, 850, -70});
  EXPECT_FLOAT_EQ(q.x(), -70) << "u is world z";
  EXPECT_FLOAT_EQ(q.y(), 30) << "v is world x";
  EXPECT_FLOAT_EQ(plane.height({30, 900, -70}), 50);
  const Vector3f back = plane.toWorld({-70, 30});
  EXPECT_TRUE(back.isApprox(Vector3f(30, 850, -70)));
}

TEST(SectionPlane, ThroughWithUpNormalKeepsTheHorizontalFrame) {
  // Girths on horizontal planes are re-measured through SectionPlane::through(point, +Y).
  const SectionPlane plane = SectionPlane::through({5, 1000, 7}, {0, 1, 0});
  EXPECT_LT((plane.u - Vector3f(0, 0, 1)).norm(), 1e-6);
  EXPECT_LT((plane.v - Vector3f(1, 0, 0)).norm(), 1e-6);
}

}  // namespace
}  // namespace scanstation::body
