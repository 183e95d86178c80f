// Cardinal splines: through their controls, smooth at the joints, local in their control, and
// fitted to hand-drawn strokes (noisy, unevenly sampled) within a millimetre or so of the curve
// the hand meant.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <random>

#include "scanstation/garment/cardinal_spline.hpp"

namespace scanstation::garment {
namespace {

using body::Point2;

CardinalSpline randomSpline(std::size_t count, float tension, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> jitter(-15, 15);
  CardinalSpline spline{{}, tension};
  for (std::size_t i = 0; i < count; ++i) spline.controls.emplace_back(30.0f * float(i) + jitter(random), 40 * std::sin(0.7f * float(i)) + jitter(random));
  return spline;
}

bool bitIdentical(const Point2& a, const Point2& b) {
  return std::bit_cast<std::uint32_t>(a.x()) == std::bit_cast<std::uint32_t>(b.x()) && std::bit_cast<std::uint32_t>(a.y()) == std::bit_cast<std::uint32_t>(b.y());
}

// A dense polyline and the distance from it, standing in for the true curve.
float distanceTo(const std::vector<Point2>& polyline, const Point2& q) {
  float best = INFINITY;
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
    const Point2 d = polyline[i + 1] - polyline[i];
    const float t = std::clamp((q - polyline[i]).dot(d) / d.squaredNorm(), 0.0f, 1.0f);
    best = std::min(best, (polyline[i] + t * d - q).norm());
  }
  return best;
}

// The largest distance of the fitted curve from the true one, and of the true one's `covered`
// points from the fit (so a fit that cuts a corner or stops short is caught too).
float deviation(const CardinalSpline& fit, const std::vector<Point2>& truth, const std::vector<Point2>& covered) {
  const std::vector<Point2> fitted = fit.sample(1.0f);
  float worst = 0;
  for (const Point2& p : fitted) worst = std::max(worst, distanceTo(truth, p));
  for (const Point2& p : covered) worst = std::max(worst, distanceTo(fitted, p));
  return worst;
}

// A quarter ellipse with semi-axes 2:1, scaled to `length` mm, as a dense polyline with the arc
// length at each vertex; and the whole ellipse it is part of.
struct Curve {
  std::vector<Point2> points, whole;
  std::vector<float> along;
  Point2 at(float s) const {
    const auto i = std::size_t(std::upper_bound(along.begin(), along.end(), s) - along.begin());
    if (i >= along.size()) return points.back();
    const float t = (s - along[i - 1]) / (along[i] - along[i - 1]);
    return points[i - 1] + t * (points[i] - points[i - 1]);
  }
  // Points every `step` mm, from `margin` mm after the start to `margin` mm before the end.
  std::vector<Point2> every(float step, float margin) const {
    std::vector<Point2> out;
    for (float s = margin; s <= along.back() - margin; s += step) out.push_back(at(s));
    return out;
  }
};

Curve quarterEllipse(float length) {
  constexpr std::size_t quarter = 20000;
  std::vector<Point2> unit;
  for (std::size_t i = 0; i <= 4 * quarter; ++i) {
    const double a = std::numbers::pi / 2 * double(i) / double(quarter);
    unit.emplace_back(float(2 * std::cos(a)), float(std::sin(a)));
  }
  double total = 0;
  for (std::size_t i = 1; i <= quarter; ++i) total += (unit[i] - unit[i - 1]).cast<double>().norm();
  Curve c;
  for (Point2& p : unit) c.whole.push_back(p * float(length / total));
  c.points.assign(c.whole.begin(), c.whole.begin() + quarter + 1);
  c.along.push_back(0);
  for (std::size_t i = 1; i <= quarter; ++i) c.along.push_back(c.along.back() + (c.points[i] - c.points[i - 1]).norm());
  return c;
}

// What a hand leaves along a curve: points between minStep and maxStep mm apart, each off by up
// to ±jitter mm in x and y.
std::vector<Point2> drawn(const Curve& curve, float minStep, float maxStep, float jitter, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> step(minStep, maxStep), off(-jitter, jitter);
  std::vector<Point2> out;
  for (float s = 0; s < curve.along.back(); s += step(random)) out.push_back(curve.at(s) + Point2(off(random), off(random)));
  out.push_back(curve.points.back() + Point2(off(random), off(random)));
  return out;
}

TEST(CardinalSpline, PassesThroughItsControls) {
  for (float tension : {0.5f, 0.0f, -0.5f, 1.0f}) {
    const CardinalSpline spline = randomSpline(9, tension, 1);
    ASSERT_EQ(spline.segmentCount(), 8u);
    for (std::size_t i = 0; i < spline.segmentCount(); ++i) {
      EXPECT_EQ(spline.point(i, 0), spline.controls[i]) << "tension " << tension << " segment " << i;
      EXPECT_EQ(spline.point(i, 1), spline.controls[i + 1]) << "tension " << tension << " segment " << i;
    }
  }
  EXPECT_EQ(CardinalSpline{}.segmentCount(), 0u);
  EXPECT_EQ((CardinalSpline{{Point2(1, 2)}}.segmentCount()), 0u);
}

TEST(CardinalSpline, TangentsAreContinuousAtTheJoints) {
  const CardinalSpline spline = randomSpline(8, 0.5f, 2);
  const float h = 1e-2f;
  const float s = (1 - spline.tension) / 2;
  for (std::size_t i = 0; i + 1 < spline.segmentCount(); ++i) {
    // Second-order one-sided differences, so the curvature (which may jump at a joint) does not bias them.
    const Point2 left = (3 * spline.point(i, 1) - 4 * spline.point(i, 1 - h) + spline.point(i, 1 - 2 * h)) / (2 * h);
    const Point2 right = (-3 * spline.point(i + 1, 0) + 4 * spline.point(i + 1, h) - spline.point(i + 1, 2 * h)) / (2 * h);
    const Point2 expected = s * (spline.controls[i + 2] - spline.controls[i]);
    EXPECT_LT((left - right).norm(), 0.05f) << "joint " << i + 1 << ": " << left.transpose() << " vs " << right.transpose();
    EXPECT_LT((left - expected).norm(), 0.05f) << "joint " << i + 1;
  }
  // At the ends the phantoms (reflections through the end controls) give the tangent 2s (P_1 - P_0).
  const std::size_t last = spline.segmentCount() - 1, n = spline.controls.size();
  const Point2 start = (-3 * spline.point(0, 0) + 4 * spline.point(0, h) - spline.point(0, 2 * h)) / (2 * h);
  const Point2 end = (3 * spline.point(last, 1) - 4 * spline.point(last, 1 - h) + spline.point(last, 1 - 2 * h)) / (2 * h);
  EXPECT_LT((start - 2 * s * (spline.controls[1] - spline.controls[0])).norm(), 0.05f);
  EXPECT_LT((end - 2 * s * (spline.controls[n - 1] - spline.controls[n - 2])).norm(), 0.05f);
}

TEST(CardinalSpline, MovingAControlChangesOnlyItsFourSegments) {
  const CardinalSpline original = randomSpline(10, 0.5f, 3);
  const std::size_t segments = original.segmentCount();
  for (std::size_t k = 0; k < original.controls.size(); ++k) {
    CardinalSpline moved = original;
    moved.controls[k] += Point2(7, -3);
    for (std::size_t i = 0; i < segments; ++i) {
      const bool near = i + 2 >= k && i <= k + 1;  // i in k-2..k+1
      bool anyChanged = false;
      for (float t : {0.0f, 0.1f, 0.37f, 0.5f, 0.81f, 1.0f}) {
        const bool same = bitIdentical(moved.point(i, t), original.point(i, t));
        if (!near) {
          EXPECT_TRUE(same) << "moving control " << k << " changed segment " << i << " at t " << t;
        }
        anyChanged |= !same;
      }
      if (near) {
        EXPECT_TRUE(anyChanged) << "moving control " << k << " left segment " << i << " alone";
      }
    }
  }
}

TEST(CardinalSpline, SamplesHoldTheControlsAndStepNoFurther) {
  const CardinalSpline spline = randomSpline(7, 0.5f, 4);
  for (float step : {10.0f, 2.5f, 0.5f}) {
    const std::vector<Point2> samples = spline.sample(step);
    std::size_t next = 0;
    for (std::size_t j = 0; j < samples.size(); ++j) {
      if (next < spline.controls.size() && samples[j] == spline.controls[next]) ++next;
      if (j > 0) {
        EXPECT_LE((samples[j] - samples[j - 1]).norm(), step * 1.0001f) << "step " << step << " sample " << j;
      }
    }
    EXPECT_EQ(next, spline.controls.size()) << "step " << step << ": not every control is among the samples, in order";
    EXPECT_EQ(samples.back(), spline.controls.back());
  }
  EXPECT_EQ(spline.sample(0), spline.controls);
  EXPECT_EQ(spline.sample(NAN), spline.controls);
  EXPECT_EQ((CardinalSpline{{Point2(1, 2)}}.sample(1)), std::vector<Point2>{Point2(1, 2)});
}

TEST(CardinalSpline, FitsANoisyHandDrawnCurve) {
  const Curve truth = quarterEllipse(600);
  const float spacing = 25;
  for (unsigned seed : {11u, 12u, 13u}) {
    const std::vector<Point2> stroke = drawn(truth, 0.3f, 4.0f, 2.0f, seed);
    const auto fit = fitCardinalSpline(stroke, spacing);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_NEAR(double(fit->controls.size()), 25.0, 1.0) << "seed " << seed;  // 600 / 25 + 1
    // The curve's ends are where the pen first and last touched, each as uncertain as the jitter
    // (up to 2 mm in x and y); everywhere else the fit follows the curve more closely than that.
    EXPECT_LT(deviation(*fit, truth.whole, truth.every(5, 5)), 1.5f) << "seed " << seed;
    EXPECT_LT((fit->controls.front() - truth.points.front()).norm(), 3.0f) << "seed " << seed;
    EXPECT_LT((fit->controls.back() - truth.points.back()).norm(), 3.0f) << "seed " << seed;
    for (std::size_t i = 1; i < fit->controls.size(); ++i)
      EXPECT_NEAR((fit->controls[i] - fit->controls[i - 1]).norm(), spacing, 0.2f * spacing) << "seed " << seed << ", controls " << i - 1 << " and " << i;
  }
}

TEST(CardinalSpline, FitsAStraightLineStraight) {
  const Point2 start(-100, 50), direction(0.6f, 0.8f);
  std::mt19937 random(5);
  std::uniform_real_distribution<float> step(0.2f, 6.0f);
  std::vector<Point2> line;
  for (float s = 0; s < 400; s += step(random)) line.push_back(start + s * direction);
  line.push_back(start + 400 * direction);
  const auto fit = fitCardinalSpline(line, 20);
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_EQ(fit->controls.size(), 21u);
  const Point2 normal(-direction.y(), direction.x());
  for (const Point2& p : fit->sample(1)) EXPECT_LT(std::abs((p - start).dot(normal)), 1e-3f) << p.transpose();
  EXPECT_LT((fit->controls.front() - start).norm(), 1.0f);
  EXPECT_LT((fit->controls.back() - (start + 400 * direction)).norm(), 1.0f);
}

TEST(CardinalSpline, FitsAHundredThousandPoints) {
  // A wave 1000 mm across, drawn with a fine pen: 100,000 points, ±1 mm of jitter.
  std::mt19937 random(6);
  std::uniform_real_distribution<float> off(-1, 1);
  std::vector<Point2> wave;
  for (std::size_t i = 0; i <= 20000; ++i) {
    const float x = float(i) * 0.05f;
    wave.emplace_back(x, 50 * std::sin(x / 100));
  }
  std::vector<Point2> stroke;
  for (std::size_t i = 0; i < 100000; ++i) {
    const float x = 1000 * float(i) / 99999;
    stroke.emplace_back(x + off(random), 50 * std::sin(x / 100) + off(random));
  }
  const auto fit = fitCardinalSpline(stroke, 20);
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_GT(fit->controls.size(), 50u);
  std::vector<Point2> coarse;
  for (std::size_t i = 0; i < wave.size(); i += 100) coarse.push_back(wave[i]);
  EXPECT_LT(deviation(*fit, wave, coarse), 1.0f);
}

TEST(CardinalSpline, FitsPointsBunchedWhereThePenRested) {
  std::vector<Point2> stroke(5000, Point2(10, 10));  // the pen rested, then drew 100 mm in a few points
  for (float x : {30.0f, 60.0f, 110.0f}) stroke.emplace_back(x, 10);
  const auto fit = fitCardinalSpline(stroke, 10);
  ASSERT_TRUE(fit) << fit.error().message;
  for (const Point2& c : fit->controls) {
    EXPECT_TRUE(c.allFinite());
    EXPECT_NEAR(c.y(), 10, 1e-3);
  }
}

TEST(CardinalSpline, RefusesDegenerateInput) {
  auto refused = [](const std::vector<Point2>& points, float spacing, float tension = 0.5f) {
    const auto fit = fitCardinalSpline(points, spacing, tension);
    EXPECT_FALSE(fit) << points.size() << " points, spacing " << spacing;
    if (fit) return std::string();
    EXPECT_EQ(fit.error().code, ErrorCode::InvalidInput);
    return fit.error().message;
  };
  EXPECT_EQ(refused({}, 10), "a spline needs at least two distinct points to fit, not 0");
  EXPECT_EQ(refused({Point2(1, 2)}, 10), "a spline needs at least two distinct points to fit, not 1");
  EXPECT_EQ(refused(std::vector<Point2>(1000, Point2(3, 4)), 10), "a spline needs at least two distinct points to fit, not 1000");
  EXPECT_EQ(refused({Point2(0, 0), Point2(4, 0)}, 10), "the polyline to fit is 4.0 mm long, under half the control spacing (10 mm)");
  EXPECT_EQ(refused({Point2(0, 0), Point2(NAN, 0), Point2(20, 0)}, 10), "point 1 of the polyline to fit is not finite");
  EXPECT_EQ(refused({Point2(0, 0), Point2(INFINITY, 0)}, 10), "point 1 of the polyline to fit is not finite");
  EXPECT_FALSE(refused({Point2(0, 0), Point2(20, 0)}, 0).empty());
  EXPECT_FALSE(refused({Point2(0, 0), Point2(20, 0)}, -5).empty());
  EXPECT_FALSE(refused({Point2(0, 0), Point2(20, 0)}, NAN).empty());
  EXPECT_FALSE(refused({Point2(0, 0), Point2(20, 0)}, 10, NAN).empty());
  EXPECT_FALSE(refused({Point2(0, 0), Point2(10000, 0)}, 1e-5f).empty());
  // Just over half the spacing is enough: a spline of two controls.
  const auto shortest = fitCardinalSpline({Point2(0, 0), Point2(6, 0)}, 10);
  ASSERT_TRUE(shortest) << shortest.error().message;
  EXPECT_EQ(shortest->controls.size(), 2u);
}

}  // namespace
}  // namespace scanstation::garment
