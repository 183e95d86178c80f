#include <gtest/gtest.h>

#include "scanstation/body/section.hpp"

namespace scanstation::body {
namespace {

TEST(Section, SquareHasItsAreaAndPerimeter) {
  const std::vector<Point2> square{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  EXPECT_FLOAT_EQ(signedArea(square), 100);
  EXPECT_FLOAT_EQ(perimeter(square), 40);
}

}  // namespace
}  // namespace scanstation::body
