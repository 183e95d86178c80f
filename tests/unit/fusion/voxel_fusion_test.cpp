#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "scanstation/fusion/clean_head.hpp"
#include "scanstation/fusion/floor.hpp"
#include "scanstation/fusion/voxel_fusion.hpp"

namespace scanstation {
namespace {

Surfel surfel(Eigen::Vector3f p, Eigen::Vector3f n, float weight, std::uint8_t head = 0) {
  return {p, n.normalized(), 0.5f, weight, head};
}

TEST(VoxelFusion, PointsOfOneVoxelFacingAlikeMergeToTheirWeightedMean) {
  const std::vector<Surfel> s = {surfel({0.2f, 0.2f, 0.2f}, {0, 0, 1}, 1, 0), surfel({1.0f, 0.2f, 0.2f}, {0, 0.2f, 1}, 3, 1)};
  const auto cloud = fuseSurfels(s, {"a", "b"}, {2.f, 0.5f, 1});
  ASSERT_EQ(cloud.points.size(), 1u);
  EXPECT_NEAR(cloud.points[0].position.x(), (0.2f * 1 + 1.0f * 3) / 4, 1e-6);
  EXPECT_NEAR(cloud.points[0].normal.norm(), 1, 1e-6);
  EXPECT_EQ(cloud.points[0].head, 1) << "the head with the larger weight names the point";
  EXPECT_FLOAT_EQ(cloud.points[0].confidence, 0.5f);
}

TEST(VoxelFusion, TheTwoSidesOfAThinPartStayApart) {
  const std::vector<Surfel> s = {surfel({0.5f, 0.5f, 0.2f}, {0, 0, 1}, 1), surfel({0.5f, 0.5f, 1.5f}, {0, 0, -1}, 1)};
  EXPECT_EQ(fuseSurfels(s, {"a"}, {2.f, 0.5f, 1}).points.size(), 2u);
}

TEST(VoxelFusion, TheResultDoesNotDependOnTheThreadCount) {
  std::vector<Surfel> s;
  for (int i = 0; i < 20000; ++i) {
    const float a = float(i) * 0.01f;
    s.push_back(surfel({100 * std::cos(a), float(i % 200), 100 * std::sin(a)}, {std::cos(a), 0, std::sin(a)}, 1));
  }
  auto sorted = [](PointCloud c) {
    std::ranges::sort(c.points, [](const CloudPoint& p, const CloudPoint& q) {
      return std::tie(p.position.x(), p.position.y(), p.position.z()) < std::tie(q.position.x(), q.position.y(), q.position.z());
    });
    return c;
  };
  const auto one = sorted(fuseSurfels(s, {"a"}, {2.f, 0.5f, 1}));
  const auto three = sorted(fuseSurfels(s, {"a"}, {2.f, 0.5f, 3}));
  ASSERT_EQ(one.points.size(), three.points.size());
  for (std::size_t i = 0; i < one.points.size(); ++i) EXPECT_EQ(one.points[i].position, three.points[i].position);
}

// An organised cloud of a plane at z = 1000 seen from the origin looking down +z, one point
// per pixel on a 1 mm grid, as a head would deliver it.
OrganisedCloud planeGrid(int w, int h) {
  OrganisedCloud c;
  c.headId = "test";
  c.width = w;
  c.height = h;
  c.viewpoint = {0, 500, 0};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      c.points.emplace_back(float(x - w / 2), 500.f + float(h / 2 - y), 1000.f);
      c.confidence.push_back(1.f);
    }
  c.valid = c.points.size();
  return c;
}

TEST(CleanHead, KeepsASmoothSurfaceWithNormalsTowardsTheHead) {
  const auto cloud = planeGrid(40, 30);
  std::vector<Surfel> out;
  const auto report = cleanHead(cloud, 0, Plane{}, ScanVolume{2000, 2000}, 1000, CleaningOptions{}, out);
  EXPECT_EQ(report.kept, std::size_t((40 - 2) * (30 - 2))) << "only the rim, without all four neighbours, goes";
  for (const auto& s : out) EXPECT_LT(s.normal.z(), -0.99f);
}

TEST(CleanHead, DropsAFlyingPixelAndItsFloorAndOutOfVolumePoints) {
  auto cloud = planeGrid(40, 30);
  cloud.points[std::size_t(15 * 40 + 20)].z() = 900;  // 100 mm in front of its neighbours
  std::vector<Surfel> out;
  auto report = cleanHead(cloud, 0, Plane{}, ScanVolume{2000, 2000}, 1000, CleaningOptions{}, out);
  EXPECT_EQ(report.flying, std::size_t(2 * 40 + 2 * 28 + 5)) << "the rim, the flyer and its four neighbours";
  for (const auto& s : out) EXPECT_NEAR(s.position.z(), 1000, 1e-3);

  out.clear();
  Plane raised;
  raised.offset = -500;  // the floor at Y = 500 puts the grid's lower half under it
  report = cleanHead(planeGrid(40, 30), 0, raised, ScanVolume{2000, 2000}, 1000, CleaningOptions{}, out);
  EXPECT_GT(report.floor, 500u);
  out.clear();
  report = cleanHead(planeGrid(40, 30), 0, Plane{}, ScanVolume{500, 2000}, 1000, CleaningOptions{}, out);
  EXPECT_EQ(report.outsideVolume, report.triangulated);
}

TEST(FloorFit, RecoversATiltedPlatformAndIgnoresTheBody) {
  OrganisedCloud c;
  c.width = 200;
  c.height = 200;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      const float px = float(x) * 5 - 500, pz = float(y) * 5 - 500;
      const float floorY = 0.002f * px + 3;  // 0.11 deg of tilt, 3 mm high
      const bool body = std::hypot(px, pz) < 150;
      c.points.emplace_back(px, body ? 400.f : floorY, pz);
      c.confidence.push_back(1.f);
    }
  const std::vector<OrganisedCloud> clouds = {c};
  const FloorFit fit = fitFloor(clouds);
  EXPECT_GT(fit.support, 30000u);
  EXPECT_NEAR(fit.plane.height({0, 3, 0}), 0, 0.01);
  EXPECT_NEAR(fit.plane.height({400, 3.8f, 0}), 0, 0.01);
  EXPECT_NEAR(fit.plane.height({0, 13, 0}), 10, 0.01);
}

}  // namespace
}  // namespace scanstation
