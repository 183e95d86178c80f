// The repairs that sliceBody makes to a scan's sections where the data stopped over a height:
// gaps (a dark band) filled whole even with scraps at their edges, and tops closed by a dome that
// rises 1.05 radii over a wide-open top but only to the apex over a crown that was already closing.
// The surface is scripted: per height, the contours a scan would have given.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "scanstation/body/slice_stack.hpp"
#include "scanstation/body/surface_sections.hpp"

namespace scanstation::body {
namespace {

Contour circle(Point2 centre, float radius, float bridged = 0) {
  Contour c;
  const int n = std::max(12, int(2 * std::numbers::pi_v<float> * radius / 2));
  for (int i = 0; i < n; ++i) {
    const float a = 2 * std::numbers::pi_v<float> * float(i) / float(n);
    c.points.push_back(centre + radius * Point2(std::cos(a), std::sin(a)));
    c.bridged.push_back(float(i) < bridged * float(n) ? 1 : 0);
  }
  return c;
}

// A scan whose horizontal section at height y is whatever `at(y)` says.
class ScriptedScan : public SurfaceSections {
 public:
  ScriptedScan(std::function<std::vector<Contour>(float)> at, float top) : at_(std::move(at)), top_(top) {}
  std::vector<Contour> section(const SectionPlane& plane, float) const override { return at_(plane.origin.y()); }
  AxisAlignedBox bounds() const override { return {{-300, 0, -300}, {300, top_, 300}}; }
  float floorHeight() const override { return 0; }
  float topAbove(const Box2&) const override { return top_; }
  bool measured() const override { return true; }

 private:
  std::function<std::vector<Contour>(float)> at_;
  float top_;
};

const Contour* largest(const Slice& slice) {
  const Contour* best = nullptr;
  for (const Contour& c : slice.contours)
    if (!best || signedArea(c.points) > signedArea(best->points)) best = &c;
  return best;
}

// Two legs up to 400 mm, nothing measured from there to 540 mm but half-guessed scraps, then
// one pelvis: the gap is filled whole, the scraps are gone, and the legs merge inside the gap.
TEST(StackRepair, BandWithScrapsAtItsEdgesIsFilledWhole) {
  const ScriptedScan scan(
      [](float y) -> std::vector<Contour> {
        if (y < 400) return {circle({0, -100}, 80), circle({0, 100}, 80)};
        if (y > 500 && y < 530) return {circle({0, -60}, 15, 0.45f)};  // hanging under the pelvis
        if (y > 420 && y < 470) return {circle({0, 180}, 12, 0.45f)};  // alone in the band
        if (y < 540) return {};
        if (y < 800) return {circle({0, 0}, 140)};
        return {};
      },
      800);
  const SliceStack stack = sliceBody(scan, 5);
  bool merged = false;
  for (const Slice& slice : stack.slices) {
    if (slice.y < 400 || slice.y > 540) continue;
    for (const Contour& c : slice.contours) {
      EXPECT_GT(signedArea(c.points), 3.14f * 40 * 40) << "a scrap survived at " << slice.y;
      EXPECT_EQ(c.bridgedFraction(), 1.0f) << "filled sections are flagged";
    }
    ASSERT_FALSE(slice.contours.empty()) << "the gap is filled at " << slice.y;
    merged = merged || slice.contours.size() == 1;
  }
  EXPECT_TRUE(merged) << "two legs and one pelvis blend into one section inside the gap";
}

// A ball of radius 90 seen up to 12 mm under its apex: the dome closes at the apex, not 1.05
// radii above the last section.
TEST(StackRepair, ClosingCrownEndsAtItsApex) {
  const float centreY = 500, r = 90, apex = centreY + r;
  const ScriptedScan scan(
      [&](float y) -> std::vector<Contour> {
        if (y < centreY - r || y > apex - 12) return {};
        return {circle({0, 0}, std::sqrt(r * r - (y - centreY) * (y - centreY)))};
      },
      apex - 12);
  const SliceStack stack = sliceBody(scan, 5);
  EXPECT_NEAR(stack.openTop, apex, 4.0f);
}

// A column that stops wide open (dark hair) gets a dome 1.05 times its radius high.
TEST(StackRepair, WideOpenTopGetsAHalfSpheroid) {
  const ScriptedScan scan([](float y) -> std::vector<Contour> { return y < 600 ? std::vector{circle({0, 0}, 80)} : std::vector<Contour>{}; }, 600);
  const SliceStack stack = sliceBody(scan, 5);
  const float lastMeasured = 597.5f;
  EXPECT_NEAR(stack.openTop, lastMeasured + 1.05f * 80, 2.0f);
  for (const Slice& slice : stack.slices)
    if (slice.y > lastMeasured + 1) {
      ASSERT_NE(largest(slice), nullptr) << "the dome reaches " << slice.y;
      EXPECT_EQ(largest(slice)->bridgedFraction(), 1.0f);
    }
}

}  // namespace
}  // namespace scanstation::body
