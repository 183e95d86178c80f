// Sections of closed meshes (exact) and of oriented point clouds (contoured, with bridged gaps):
// core/body/surface_sections.hpp, on shapes built here whose sections are known.

#include "scanstation/body/surface_sections.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>

#include "scanstation/mesh/mesh_topology.hpp"

namespace scanstation::body {
namespace {

using Eigen::Vector3f;
constexpr float pi = std::numbers::pi_v<float>;
constexpr float inf = std::numeric_limits<float>::infinity();

// ---- shapes ----------------------------------------------------------------------------------

// A closed UV sphere, counter-clockwise seen from outside: `bands` latitude bands (odd, so no
// ring of vertices lies on the equator) of `segments` quads, fans at the poles.
TriangleMesh uvSphere(const Vector3f& centre, float radius, int segments, int bands) {
  TriangleMesh mesh;
  mesh.vertices.push_back(centre + Vector3f(0, radius, 0));  // north pole: 0
  for (int i = 1; i < bands; ++i) {
    const float theta = pi * float(i) / float(bands);
    for (int j = 0; j < segments; ++j) {
      const float phi = 2 * pi * float(j) / float(segments);
      mesh.vertices.push_back(centre + radius * Vector3f(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                         std::sin(theta) * std::sin(phi)));
    }
  }
  const auto south = std::uint32_t(mesh.vertices.size());
  mesh.vertices.push_back(centre - Vector3f(0, radius, 0));
  auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.push_back({0, ring(1, j + 1), ring(1, j)});
    for (int i = 1; i + 1 < bands; ++i) {
      mesh.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
    }
    mesh.triangles.push_back({south, ring(bands - 1, j), ring(bands - 1, j + 1)});
  }
  return mesh;
}

TriangleMesh testSphere() { return uvSphere({0, 0, 0}, 80, 256, 129); }

// Deterministic noise: a hash of (seed, index) to approximately N(0, 1) (a sum of four uniforms).
float noise(std::uint64_t seed, std::uint64_t index) {
  auto next = [](std::uint64_t& x) {  // splitmix64
    x += 0x9e3779b97f4a7c15ull;
    std::uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  std::uint64_t state = seed * 0x100000001b3ull + index;
  double sum = 0;
  for (int k = 0; k < 4; ++k) sum += double(next(state) >> 11) / double(1ull << 53);
  return float((sum - 2) * std::sqrt(3.0));
}

// The signed angle from a to b, wrapped to (-pi, pi].
float wrapped(float a) { return std::atan2(std::sin(a), std::cos(a)); }

// Points on the vertical cylinder round (cx, cz), y in [0, height], about `spacing` apart, with
// outward normals and 0.3 mm (sigma) of noise along the normal and jitter along the surface;
// the points within `gapHalfDegrees` of the direction `gapAt` (radians in the x-z plane, 0 = +X,
// pi/2 = +Z) are left out.
void addCylinder(PointCloud& cloud, float cx, float cz, float radius, float height, float spacing, float gapAt = 0,
                 float gapHalfDegrees = 0, std::uint64_t seed = 1) {
  const int around = int(std::round(2 * pi * radius / spacing));
  const int rows = int(std::round(height / spacing));
  std::uint64_t index = 0;
  for (int row = 0; row <= rows; ++row) {
    for (int k = 0; k < around; ++k, index += 4) {
      const float a = 2 * pi * (float(k) + 0.3f * noise(seed, index)) / float(around);
      if (gapHalfDegrees > 0 && std::abs(wrapped(a - gapAt)) < gapHalfDegrees * pi / 180) continue;
      const Vector3f n(std::cos(a), 0, std::sin(a));
      const float r = radius + 0.3f * noise(seed, index + 1);
      const float y = (float(row) + 0.3f * noise(seed, index + 2)) * spacing;
      CloudPoint p;
      p.position = Vector3f(cx, y, cz) + r * n;
      p.normal = n;
      p.confidence = 1;
      cloud.points.push_back(p);
    }
  }
}

// ---- meshSections ----------------------------------------------------------------------------

TEST(MeshSections, TestSphereIsAClosedOutwardMesh) {
  const TriangleMesh sphere = testSphere();
  const MeshTopologyReport report = analyseTopology(sphere);
  EXPECT_TRUE(report.closedOrientedManifold()) << report.describe();
  EXPECT_GT(enclosedVolume(sphere), 0) << "outward (counter-clockwise from outside)";
}

TEST(MeshSections, EquatorOfASphereIsOneCounterClockwiseCircle) {
  auto surface = meshSections(testSphere());
  ASSERT_TRUE(surface) << surface.error().message;
  const std::vector<Contour> contours = (*surface)->section(SectionPlane::horizontal(0));
  ASSERT_EQ(contours.size(), 1u);
  const Contour& c = contours[0];
  const float circumference = 2 * pi * 80;
  EXPECT_NEAR(perimeter(c.points), circumference, 0.005f * circumference);
  EXPECT_NEAR(tapeLength(c.points), circumference, 0.005f * circumference);
  EXPECT_GT(signedArea(c.points), 0) << "counter-clockwise seen from +Y";
  EXPECT_NEAR(signedArea(c.points), pi * 80 * 80, 0.01f * pi * 80 * 80);
  ASSERT_EQ(c.bridged.size(), c.points.size());
  for (std::uint8_t b : c.bridged) EXPECT_EQ(b, 0);
  EXPECT_FALSE(c.anyBridged());
  for (const Point2& q : c.points) EXPECT_NEAR(q.norm(), 80, 0.1f);
}

TEST(MeshSections, SectionOffTheEquatorIsTheSmallerCircle) {
  auto surface = meshSections(testSphere());
  ASSERT_TRUE(surface) << surface.error().message;
  const std::vector<Contour> contours = (*surface)->section(SectionPlane::horizontal(48));
  ASSERT_EQ(contours.size(), 1u);
  const float circumference = 2 * pi * 64;  // sqrt(80^2 - 48^2)
  EXPECT_NEAR(perimeter(contours[0].points), circumference, 0.005f * circumference);
  EXPECT_GT(signedArea(contours[0].points), 0);
}

TEST(MeshSections, VerticesOnThePlaneGiveNoRepeatedPoints) {
  // An even number of bands puts a ring of vertices on the equator; make it exactly y = 0.
  TriangleMesh sphere = uvSphere({0, 0, 0}, 80, 64, 32);
  for (Vector3f& v : sphere.vertices)
    if (std::abs(v.y()) < 1e-3f) v.y() = 0;
  auto surface = meshSections(sphere);
  ASSERT_TRUE(surface) << surface.error().message;
  const std::vector<Contour> contours = (*surface)->section(SectionPlane::horizontal(0));
  ASSERT_EQ(contours.size(), 1u);
  const Contour& c = contours[0];
  EXPECT_NEAR(perimeter(c.points), 2 * pi * 80, 0.005f * 2 * pi * 80);
  EXPECT_GT(signedArea(c.points), 0);
  // Each vertex on the plane is one point of the section, not one per edge through it: repeated
  // points make zero-area triangles in the surface woven from the sections.
  std::size_t repeats = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if ((c.points[(i + 1) % c.size()] - c.points[i]).norm() < 1e-3f) ++repeats;
  EXPECT_EQ(repeats, 0u) << "of " << c.size() << " points";
}

TEST(MeshSections, PlaneAboveTheMeshGivesNoContour) {
  auto surface = meshSections(testSphere());
  ASSERT_TRUE(surface) << surface.error().message;
  EXPECT_TRUE((*surface)->section(SectionPlane::horizontal(90)).empty());
  EXPECT_TRUE((*surface)->section(SectionPlane::horizontal(-85)).empty());
}

TEST(MeshSections, TiltedPlaneThroughTheCentreGivesOneGreatCircle) {
  auto surface = meshSections(testSphere());
  ASSERT_TRUE(surface) << surface.error().message;
  const SectionPlane plane = SectionPlane::through({0, 0, 0}, Vector3f(0.5f, 0.7f, -0.3f).normalized());
  const std::vector<Contour> contours = (*surface)->section(plane);
  ASSERT_EQ(contours.size(), 1u);
  const float circumference = 2 * pi * 80;
  EXPECT_NEAR(perimeter(contours[0].points), circumference, 0.005f * circumference);
  EXPECT_GT(signedArea(contours[0].points), 0) << "counter-clockwise seen from the normal's tip";
  // The contour lies on the sphere, in the plane's own frame.
  for (const Point2& q : contours[0].points) EXPECT_NEAR(plane.toWorld(q).norm(), 80, 0.3f);
}

TEST(MeshSections, ReversedNormalStillGivesACounterClockwiseContour) {
  auto surface = meshSections(testSphere());
  ASSERT_TRUE(surface) << surface.error().message;
  const std::vector<Contour> contours = (*surface)->section(SectionPlane::through({0, 10, 0}, {0, -1, 0}));
  ASSERT_EQ(contours.size(), 1u);
  EXPECT_GT(signedArea(contours[0].points), 0);
}

TEST(MeshSections, ReachLeavesOutContoursFarFromTheOrigin) {
  auto surface = meshSections(testSphere());
  ASSERT_TRUE(surface) << surface.error().message;
  // The circle of radius 80 round (0, 0) seen from a plane origin 300 mm away: 220 mm off.
  const SectionPlane plane = SectionPlane::through({300, 0, 0}, {0, 1, 0});
  EXPECT_TRUE((*surface)->section(plane, 100).empty());
  EXPECT_EQ((*surface)->section(plane, 250).size(), 1u);
  EXPECT_EQ((*surface)->section(plane, inf).size(), 1u);
}

TEST(MeshSections, TwoSpheresGiveTwoContours) {
  TriangleMesh a = uvSphere({-150, 0, 0}, 80, 128, 65), b = uvSphere({150, 0, 0}, 80, 128, 65);
  const auto offset = std::uint32_t(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  auto surface = meshSections(a);
  ASSERT_TRUE(surface) << surface.error().message;
  const std::vector<Contour> contours = (*surface)->section(SectionPlane::horizontal(0));
  ASSERT_EQ(contours.size(), 2u);
  const float left = areaCentroid(contours[0].points).y(), right = areaCentroid(contours[1].points).y();
  EXPECT_NEAR(std::min(left, right), -150, 1);  // v is world x
  EXPECT_NEAR(std::max(left, right), 150, 1);
}

TEST(MeshSections, HorizontalSectionsAnswerPerHeight) {
  auto surface = meshSections(testSphere());
  ASSERT_TRUE(surface) << surface.error().message;
  const std::vector<float> heights{-100, -40, 0, 40, 100};
  const auto sections = (*surface)->horizontalSections(heights, 2);
  ASSERT_EQ(sections.size(), heights.size());
  EXPECT_TRUE(sections[0].empty());
  EXPECT_TRUE(sections[4].empty());
  for (std::size_t k = 1; k < 4; ++k) {
    ASSERT_EQ(sections[k].size(), 1u) << "height " << heights[k];
    const float r = std::sqrt(80.0f * 80 - heights[k] * heights[k]);
    EXPECT_NEAR(perimeter(sections[k][0].points), 2 * pi * r, 0.005f * 2 * pi * r);
  }
}

TEST(MeshSections, FloorIsTheLowestVertexAndTopIsTheHighestAboveABox) {
  auto surface = meshSections(uvSphere({0, 500, 0}, 80, 64, 33));
  ASSERT_TRUE(surface) << surface.error().message;
  EXPECT_FLOAT_EQ((*surface)->floorHeight(), 420);
  EXPECT_NEAR((*surface)->bounds().max.y(), 580, 1e-3);
  EXPECT_FALSE((*surface)->measured());
  EXPECT_NEAR((*surface)->topAbove(Box2{{-5, -5}, {5, 5}}), 580, 1e-3);
  // Off to the side the sphere is lower.
  const float side = (*surface)->topAbove(Box2{{60, -5}, {70, 5}});
  EXPECT_LT(side, 560);
  EXPECT_GT(side, 500);
}

TEST(MeshSections, EmptyMeshIsRefused) {
  auto surface = meshSections(TriangleMesh{});
  ASSERT_FALSE(surface);
  EXPECT_EQ(surface.error().code, ErrorCode::InvalidInput);
  EXPECT_FALSE(surface.error().message.empty());
}

TEST(MeshSections, MeshWithAnIndexOutOfRangeIsRefused) {
  TriangleMesh mesh = uvSphere({0, 0, 0}, 80, 16, 9);
  mesh.triangles[3][1] = std::uint32_t(mesh.vertices.size() + 7);
  auto surface = meshSections(mesh);
  ASSERT_FALSE(surface);
  EXPECT_FALSE(surface.error().message.empty());
}

// ---- cloudSections ---------------------------------------------------------------------------

TEST(CloudSections, WholeCylinderGivesItsCircumference) {
  PointCloud cloud;
  addCylinder(cloud, 0, 0, 60, 120, 1.5f);
  auto surface = cloudSections(cloud);
  ASSERT_TRUE(surface) << surface.error().message;
  EXPECT_TRUE((*surface)->measured());
  EXPECT_EQ((*surface)->floorHeight(), 0);
  const std::vector<Contour> contours = (*surface)->section(SectionPlane::horizontal(60));
  ASSERT_EQ(contours.size(), 1u);
  const Contour& c = contours[0];
  const float circumference = 2 * pi * 60;
  EXPECT_NEAR(tapeLength(c.points), circumference, 0.01f * circumference);
  EXPECT_GT(signedArea(c.points), 0) << "counter-clockwise";
  EXPECT_EQ(c.bridged.size(), c.points.size());
  EXPECT_EQ(c.bridgedFraction(), 0);
  EXPECT_FALSE(c.anyBridged());
  const Point2 centre = areaCentroid(c.points);
  EXPECT_LT(centre.norm(), 1.0f);
}

TEST(CloudSections, CylinderWithAMissingArcIsBridgedIntoOneContour) {
  PointCloud cloud;
  addCylinder(cloud, 0, 0, 60, 120, 1.5f, pi / 2, 35);  // 70 degrees missing at the front (+Z)
  auto surface = cloudSections(cloud);
  ASSERT_TRUE(surface) << surface.error().message;
  const std::vector<Contour> contours = (*surface)->section(SectionPlane::horizontal(60));
  ASSERT_EQ(contours.size(), 1u);
  const Contour& c = contours[0];
  const float circumference = 2 * pi * 60;
  EXPECT_NEAR(tapeLength(c.points), circumference, 0.02f * circumference);
  EXPECT_GT(signedArea(c.points), 0);
  EXPECT_TRUE(c.anyBridged());
  EXPECT_GT(c.bridgedFraction(), 0.1f);
  EXPECT_LT(c.bridgedFraction(), 0.3f);
  // The bridged points are the front ones (u is world z).
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.bridged[i]) {
      EXPECT_GT(c.points[i].x(), 30) << "bridged point " << i << " is not in the gap";
    }
}

TEST(CloudSections, TwoCylindersWithFacingGapsStayApart) {
  PointCloud cloud;
  // Centres at x = -75 and +75 (30 mm between the surfaces); the facing 80 degrees of each
  // (towards +X on the right one, towards -X on the left one) are missing, as the inner thighs.
  addCylinder(cloud, -75, 0, 60, 120, 1.5f, 0, 40, 1);
  addCylinder(cloud, 75, 0, 60, 120, 1.5f, pi, 40, 2);
  auto surface = cloudSections(cloud);
  ASSERT_TRUE(surface) << surface.error().message;
  const std::vector<Contour> contours = (*surface)->section(SectionPlane::horizontal(60));
  ASSERT_EQ(contours.size(), 2u) << "the two bridged limbs must not fuse into one contour";
  const float circumference = 2 * pi * 60;
  std::array<float, 2> x{};
  for (std::size_t k = 0; k < 2; ++k) {
    const Contour& c = contours[k];
    EXPECT_NEAR(tapeLength(c.points), circumference, 0.03f * circumference) << "contour " << k;
    EXPECT_GT(signedArea(c.points), 0);
    EXPECT_TRUE(c.anyBridged());
    x[k] = areaCentroid(c.points).y();  // v is world x
  }
  EXPECT_NEAR(std::min(x[0], x[1]), -75, 6);
  EXPECT_NEAR(std::max(x[0], x[1]), 75, 6);
}

TEST(CloudSections, PlaneAboveTheCloudGivesNoContour) {
  PointCloud cloud;
  addCylinder(cloud, 0, 0, 60, 120, 1.5f);
  auto surface = cloudSections(cloud);
  ASSERT_TRUE(surface) << surface.error().message;
  EXPECT_TRUE((*surface)->section(SectionPlane::horizontal(200)).empty());
}

TEST(CloudSections, EmptyCloudIsRefusedWithAMessage) {
  auto surface = cloudSections(PointCloud{});
  ASSERT_FALSE(surface);
  EXPECT_EQ(surface.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(surface.error().message.find("empty"), std::string::npos) << surface.error().message;
}

TEST(CloudSections, NaNPointIsRefused) {
  PointCloud cloud;
  addCylinder(cloud, 0, 0, 60, 30, 3);
  cloud.points[17].position.y() = std::numeric_limits<float>::quiet_NaN();
  auto surface = cloudSections(cloud);
  ASSERT_FALSE(surface);
  EXPECT_EQ(surface.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(surface.error().message.find("17"), std::string::npos) << surface.error().message;
  EXPECT_NE(surface.error().message.find("finite"), std::string::npos) << surface.error().message;
}

TEST(CloudSections, NaNNormalIsRefused) {
  PointCloud cloud;
  addCylinder(cloud, 0, 0, 60, 30, 3);
  cloud.points[5].normal.x() = std::numeric_limits<float>::infinity();
  auto surface = cloudSections(cloud);
  ASSERT_FALSE(surface);
  EXPECT_NE(surface.error().message.find("5"), std::string::npos) << surface.error().message;
}

TEST(CloudSections, BadOptionsAreRefused) {
  PointCloud cloud;
  addCylinder(cloud, 0, 0, 60, 30, 3);
  CloudSectionOptions options;
  options.cellMm = 0;
  EXPECT_FALSE(cloudSections(cloud, options));
  options = {};
  options.kernelMm = 1;  // smaller than a cell
  EXPECT_FALSE(cloudSections(cloud, options));
  options = {};
  options.slabMm = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(cloudSections(cloud, options));
}

}  // namespace
}  // namespace scanstation::body
