#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scanstation/rig/patterns.hpp"

namespace scanstation {

TEST(PatternSet, FrameOrderIsReferencesThenGrayPairsThenPhase) {
  PatternSet set{3, 4, 16};
  const auto frames = set.frames();
  ASSERT_EQ(frames.size(), 12u);
  EXPECT_EQ(frames[0].name(), "white");
  EXPECT_EQ(frames[1].name(), "black");
  EXPECT_EQ(frames[2].name(), "gray0");
  EXPECT_EQ(frames[3].name(), "gray0-inv");
  EXPECT_EQ(frames[7].name(), "gray2-inv");
  EXPECT_EQ(frames[8].name(), "phase0");
  EXPECT_EQ(frames[11].name(), "phase3");
}

TEST(PatternSet, GrayBitsDecodeBackToTheStripeOfEveryColumn) {
  const PatternSet set{8, 4, 16};
  const int width = 1024;
  for (int column = 0; column < width; ++column) {
    int gray = 0;
    for (int bit = 0; bit < set.grayBits; ++bit) {
      const double on = set.intensity({PatternKind::Gray, bit}, column, width);
      const double off = set.intensity({PatternKind::GrayInverse, bit}, column, width);
      ASSERT_EQ(on + off, 1.0);
      gray = (gray << 1) | (on > off ? 1 : 0);
    }
    int binary = 0;
    for (int g = gray; g != 0; g >>= 1) binary ^= g;
    EXPECT_EQ(binary, column / 4) << "column " << column;
  }
}

TEST(PatternSet, PhaseStepsRecoverTheColumnWithinAPeriod) {
  const PatternSet set{8, 4, 16};
  for (double u = 0; u < 64; u += 0.25) {
    double s = 0, c = 0;
    for (int k = 0; k < set.phaseSteps; ++k) {
      const double delta = 2 * std::numbers::pi * k / set.phaseSteps;
      const double i = set.intensity({PatternKind::Phase, k}, u, 1024);
      s += i * std::sin(delta);
      c += i * std::cos(delta);
    }
    const double expected = 2 * std::numbers::pi * u / set.phasePeriodPx;
    // Compare on the circle: the decoded phase is only defined modulo 2 pi.
    EXPECT_NEAR(std::remainder(std::atan2(-s, c) - expected, 2 * std::numbers::pi), 0.0, 1e-9) << "u " << u;
  }
}

}  // namespace scanstation
