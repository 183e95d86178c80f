// Weaving stacks of rings (core/body/ring_weave.hpp): capped, a closed oriented 2-manifold;
// open, a surface whose only boundaries are the end rings -- including where one ring splits in
// two (trousers at the crotch) or three join into one (a top at the armpits).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scanstation/body/ring_weave.hpp"
#include "scanstation/mesh/mesh_topology.hpp"
#include "scanstation/mesh/self_intersection.hpp"

namespace scanstation::body {
namespace {

std::vector<Point2> circle(Point2 centre, float radius, int n) {
  std::vector<Point2> ring;
  for (int i = 0; i < n; ++i) {
    const float a = 2 * std::numbers::pi_v<float> * float(i) / float(n);
    ring.push_back(centre + radius * Point2(std::cos(a), std::sin(a)));
  }
  return ring;
}

// A pelvis ring over `upper` levels above two leg rings over `lower` levels, every 10 mm.
RingStack trousers(int lower, int upper) {
  RingStack stack;
  for (int k = 0; k < lower; ++k) stack.levels.push_back({10.0f * float(k), {circle({0, -60}, 55, 24), circle({0, 60}, 55, 24)}});
  for (int k = 0; k < upper; ++k) stack.levels.push_back({10.0f * float(lower + k), {circle({0, 0}, 130, 48)}});
  stack.links.resize(stack.levels.size() - 1);
  for (int k = 0; k + 1 < lower; ++k) stack.links[std::size_t(k)] = {{0, 0}, {1, 1}};
  stack.links[std::size_t(lower - 1)] = {{0, 0}, {1, 0}};
  for (int k = lower; k + 1 < lower + upper; ++k) stack.links[std::size_t(k)] = {{0, 0}};
  return stack;
}

TEST(RingWeave, OpenTubeHasItsTwoEndsAsItsOnlyBoundary) {
  RingStack stack;
  for (int k = 0; k < 5; ++k) stack.levels.push_back({10.0f * float(k), {circle({0, 0}, 50, 32)}});
  stack.links.assign(4, {{0, 0}});
  const WovenRings woven = weaveRings(stack, RingEnds::Open);
  const MeshTopologyReport report = analyseTopology(woven.mesh);
  EXPECT_EQ(woven.mesh.vertices.size(), 5u * 32u);
  EXPECT_EQ(woven.origins.size(), woven.mesh.vertices.size());
  EXPECT_EQ(report.boundaryEdges, 2u * 32u) << report.describe();
  EXPECT_EQ(report.nonManifoldEdges, 0u);
  EXPECT_EQ(report.inconsistentEdges, 0u);
  EXPECT_EQ(report.faces, 4u * 2u * 32u);
}

TEST(RingWeave, CappedTrousersAreAClosedOrientedManifold) {
  const WovenRings woven = weaveRings(trousers(6, 6), RingEnds::Capped);
  const MeshTopologyReport report = analyseTopology(woven.mesh);
  EXPECT_TRUE(report.closedOrientedManifold()) << report.describe();
  EXPECT_EQ(report.components, 1u);
  EXPECT_TRUE(findSelfIntersections(woven.mesh).empty());
}

TEST(RingWeave, OpenTrousersHaveAWaistAndTwoLegHems) {
  const RingStack stack = trousers(6, 6);
  const WovenRings woven = weaveRings(stack, RingEnds::Open);
  const MeshTopologyReport report = analyseTopology(woven.mesh);
  EXPECT_EQ(report.boundaryEdges, 48u + 2u * 24u) << report.describe();
  EXPECT_EQ(report.nonManifoldEdges, 0u);
  EXPECT_EQ(report.inconsistentEdges, 0u);
  EXPECT_TRUE(findSelfIntersections(woven.mesh).empty());
}

TEST(RingWeave, RingsLinkedToNothingAreLeftOut) {
  RingStack stack;
  stack.levels.push_back({0, {circle({0, 0}, 50, 16), circle({0, 300}, 20, 8)}});
  stack.levels.push_back({10, {circle({0, 0}, 50, 16)}});
  stack.links = {{{0, 0}}};
  const WovenRings woven = weaveRings(stack, RingEnds::Open);
  EXPECT_EQ(woven.mesh.vertices.size(), 32u);
}

}  // namespace
}  // namespace scanstation::body
