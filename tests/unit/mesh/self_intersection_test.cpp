#include "scanstation/mesh/self_intersection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>

#include "scanstation/io/mesh_obj.hpp"

#include "test_meshes.hpp"

namespace scanstation {
namespace {

using test::icosphere;

namespace fs = std::filesystem;
using Eigen::Vector3f;

// `b` appended to `a`, its indices shifted and its vertices moved by `offset`.
TriangleMesh merged(TriangleMesh a, const TriangleMesh& b, const Vector3f& offset) {
  const auto base = static_cast<std::uint32_t>(a.vertices.size());
  for (const auto& v : b.vertices) a.vertices.push_back(v + offset);
  for (const auto& [i, j, k] : b.triangles) a.triangles.push_back({i + base, j + base, k + base});
  return a;
}

// Each triangle split in four at its edges' midpoints, in its own plane: the same surface.
TriangleMesh splitFlat(const TriangleMesh& mesh) {
  TriangleMesh finer{mesh.vertices, {}};
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
  const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    auto [it, added] = midpoints.emplace(std::minmax(a, b), static_cast<std::uint32_t>(finer.vertices.size()));
    if (added) finer.vertices.push_back((finer.vertices[a] + finer.vertices[b]) / 2);
    return it->second;
  };
  for (const auto& [a, b, c] : mesh.triangles) {
    const auto ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    finer.triangles.insert(finer.triangles.end(), {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
  }
  return finer;
}

TEST(SelfIntersection, IcosphereHasNone) {
  for (int levels : {0, 2, 4}) EXPECT_TRUE(findSelfIntersections(icosphere(levels)).empty()) << levels << " levels";
}

TEST(SelfIntersection, InterpenetratingSpheresAreFoundWhereTheyCross) {
  const auto sphere = icosphere(3);
  const auto faces = static_cast<std::uint32_t>(sphere.triangles.size());
  const auto pairs = findSelfIntersections(merged(sphere, sphere, Vector3f(1, 0.1f, 0)), 100000);
  ASSERT_FALSE(pairs.empty());
  // Every pair is one face of each sphere, near their circle of contact (x = 0.5).
  const auto mesh = merged(sphere, sphere, Vector3f(1, 0.1f, 0));
  for (const auto& [a, b] : pairs) {
    ASSERT_LT(a, faces);
    ASSERT_GE(b, faces);
    EXPECT_NEAR(mesh.vertices[mesh.triangles[a][0]].x(), 0.5, 0.3);
  }
  // The circle of contact (circumference ~5.4) crosses at least 5.4 / 0.16 (the longest edge)
  // faces of each sphere, each meeting a face of the other.
  EXPECT_GT(pairs.size(), 34u);
}

TEST(SelfIntersection, SeparateSpheresHaveNone) {
  const auto sphere = icosphere(3);
  EXPECT_TRUE(findSelfIntersections(merged(sphere, sphere, Vector3f(2.01f, 0, 0))).empty());
}

TEST(SelfIntersection, VertexPushedThroughTheOppositeSideIsFound) {
  auto mesh = icosphere(2);
  mesh.vertices[0] *= -1.5f;  // its five faces now pierce the far side of the sphere
  const auto pairs = findSelfIntersections(mesh);
  ASSERT_FALSE(pairs.empty());
  for (const auto& [a, b] : pairs) {
    const bool touchesPushed =
        std::ranges::count(mesh.triangles[a], 0u) + std::ranges::count(mesh.triangles[b], 0u) > 0;
    EXPECT_TRUE(touchesPushed) << a << " " << b;
  }
}

TEST(SelfIntersection, AdjacentTrianglesFoldedOntoEachOtherAreFound) {
  // Two triangles on edge 0-1; corner 3 is on corner 2's side in the same plane: a fold.
  const TriangleMesh folded{{{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, 0.5f, 0}}, {{0, 1, 2}, {1, 0, 3}}};
  const auto pairs = findSelfIntersections(folded);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].faceA, 0u);
  EXPECT_EQ(pairs[0].faceB, 1u);

  // Unfolded (corner 3 across the edge), or a sharp but real crease: they only share the edge.
  TriangleMesh flat = folded;
  flat.vertices[3] = {0.5f, -0.5f, 0};
  EXPECT_TRUE(findSelfIntersections(flat).empty());
  TriangleMesh crease = folded;
  crease.vertices[3] = {0.5f, 0.5f, 0.01f};
  EXPECT_TRUE(findSelfIntersections(crease).empty());
}

TEST(SelfIntersection, TetrahedraTouchingAtACornerAreNotReported) {
  TriangleMesh mesh{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}},
                    {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 4, 5}, {0, 6, 4}, {0, 5, 6}, {4, 6, 5}}};
  EXPECT_TRUE(findSelfIntersections(mesh).empty());
  // Pushed into each other, the same corner shared, they do cross.
  mesh.vertices[4] = {0.5f, 0.2f, 0.2f};
  EXPECT_FALSE(findSelfIntersections(mesh).empty());
}

TEST(SelfIntersection, TrianglesSharingACornerCountOnlyWhenTheyMeetElsewhere) {
  // Triangle 0 in the plane z = 0; triangle 1 stands on corner 0 and cuts through it.
  TriangleMesh mesh{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 0.5f, 1}, {1, 0.5f, -1}}, {{0, 1, 2}, {0, 3, 4}}};
  EXPECT_EQ(findSelfIntersections(mesh).size(), 1u);
  // Leaning the other way it meets the plane outside triangle 0: only the corner is common.
  mesh.vertices[3] = {-1, -0.5f, 1};
  mesh.vertices[4] = {-1, -0.5f, -1};
  EXPECT_TRUE(findSelfIntersections(mesh).empty());
}

TEST(SelfIntersection, CoplanarTrianglesSharingACornerCountWhenTheyOverlap) {
  TriangleMesh mesh{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {2, 1, 0}, {1, 2, 0}}, {{0, 1, 2}, {0, 3, 4}}};
  EXPECT_EQ(findSelfIntersections(mesh).size(), 1u);  // the second lies inside the first's wedge
  mesh.vertices[3] = {0, -2, 0};
  mesh.vertices[4] = {2, -1, 0};
  EXPECT_TRUE(findSelfIntersections(mesh).empty());  // side by side in one plane
  mesh.vertices[4] = {1, 0, 0};
  EXPECT_TRUE(findSelfIntersections(mesh).empty());  // side by side, along one edge direction
}

TEST(SelfIntersection, CoplanarTrianglesWithoutSharedCornersCountWhenTheyOverlap) {
  // A star of David in z = 0: the edges cross, no corner lies inside the other triangle.
  TriangleMesh star{{{0, 0, 0}, {2, 0, 0}, {1, 1.732f, 0}, {0, 1.155f, 0}, {2, 1.155f, 0}, {1, -0.577f, 0}},
                    {{0, 1, 2}, {3, 5, 4}}};
  EXPECT_EQ(findSelfIntersections(star).size(), 1u);
  for (int i = 3; i < 6; ++i) star.vertices[i].x() += 3;  // side by side
  EXPECT_TRUE(findSelfIntersections(star).empty());
  // One inside the other: no edges cross.
  const TriangleMesh nested{{{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {1, 1, 0}, {2, 1, 0}, {1, 2, 0}}, {{0, 1, 2}, {3, 4, 5}}};
  EXPECT_EQ(findSelfIntersections(nested).size(), 1u);
}

TEST(SelfIntersection, NearlyFlatQuadSplitFlatHasNone) {
  // A quad of the shipped body (vertices 1793 1794 1778 1777), flat to about 1 um, so that the
  // split triangles lie within rounding of each other's planes without touching. Snapping the
  // corners near a plane onto it once made two of them "overlap".
  const TriangleMesh quad{{{-103.21f, 1284.95f, 3.70f},
                           {-103.07f, 1285.96f, 3.81f},
                           {-104.0f, 1287.24f, 3.41f},
                           {-105.63f, 1285.73f, 2.56f}},
                          {{0, 1, 2}, {0, 2, 3}}};
  EXPECT_TRUE(findSelfIntersections(quad).empty());
  EXPECT_TRUE(findSelfIntersections(splitFlat(quad)).empty());
}

TEST(SelfIntersection, StopsAtTheLimitWithPairsSorted) {
  const auto sphere = icosphere(3);
  const auto mesh = merged(sphere, sphere, Vector3f(1, 0, 0));
  const auto all = findSelfIntersections(mesh, 100000);
  ASSERT_GT(all.size(), 5u);
  EXPECT_EQ(findSelfIntersections(mesh, 5).size(), 5u);
  EXPECT_EQ(findSelfIntersections(mesh, 0).size(), 0u);
  EXPECT_EQ(findSelfIntersections(mesh).size(), std::min<std::size_t>(all.size(), 100));
  for (std::size_t i = 1; i < all.size(); ++i)
    EXPECT_TRUE(std::pair(all[i - 1].faceA, all[i - 1].faceB) < std::pair(all[i].faceA, all[i].faceB));
}

TEST(SelfIntersection, ShippedBodyAgreesWithItsRecord) {
  const auto dir = fs::path(SCANSTATION_SOURCE_DIR) / "tests/data/bodies/mh_male_average";
  const auto mesh = readObj(dir / "body.obj");
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
  std::ifstream json(dir / "body.json");
  const auto record = nlohmann::json::parse(json, nullptr, false);
  ASSERT_FALSE(record.is_discarded());
  const auto recorded = record.at("self_intersecting_triangle_pairs").get<std::size_t>();
  const auto found = findSelfIntersections(*mesh);
  if (recorded == 0)
    EXPECT_TRUE(found.empty()) << found.size() << " pairs, first " << found[0].faceA << " " << found[0].faceB;
  else
    EXPECT_FALSE(found.empty()) << "body.json records " << recorded;
}

TEST(SelfIntersection, ShippedBodySplitFlatHasNone) {
  // The same surface in four times the triangles: nearly flat neighbours everywhere.
  const auto mesh = readObj(fs::path(SCANSTATION_SOURCE_DIR) / "tests/data/bodies/mh_male_average/body.obj");
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
  const auto found = findSelfIntersections(splitFlat(*mesh));
  EXPECT_TRUE(found.empty()) << found.size() << " pairs, first " << found[0].faceA << " " << found[0].faceB;
}

}  // namespace
}  // namespace scanstation
