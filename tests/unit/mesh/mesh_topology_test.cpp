#include "scanstation/mesh/mesh_topology.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <utility>

#include "scanstation/io/mesh_obj.hpp"

#include "test_meshes.hpp"

namespace scanstation {
namespace {

using test::icosphere;

namespace fs = std::filesystem;
using Eigen::Vector3f;

// Outward-facing (counter-clockwise from outside) unit tetrahedron at the origin.
TriangleMesh tetrahedron() {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
}

// Outward-facing cube [0, side]^3: vertex x + 2y + 4z.
TriangleMesh cube(float side) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    const auto bit = [i](int k) { return static_cast<float>((i >> k) & 1); };
    mesh.vertices.emplace_back(side * bit(0), side * bit(1), side * bit(2));
  }
  mesh.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return mesh;
}

// Torus of n x m quads, two triangles each, outward-facing.
TriangleMesh torus(std::uint32_t n, std::uint32_t m) {
  TriangleMesh mesh;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = 0; j < m; ++j) {
      const float u = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / static_cast<float>(n);
      const float v = 2.0f * std::numbers::pi_v<float> * static_cast<float>(j) / static_cast<float>(m);
      mesh.vertices.emplace_back((3 + std::cos(v)) * std::cos(u), (3 + std::cos(v)) * std::sin(u), std::sin(v));
    }
  }
  const auto at = [&](std::uint32_t i, std::uint32_t j) { return (i % n) * m + (j % m); };
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = 0; j < m; ++j) {
      mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return mesh;
}

// `b` appended to `a`, its indices shifted and its vertices moved by `offset`.
TriangleMesh merged(TriangleMesh a, const TriangleMesh& b, const Vector3f& offset) {
  const auto base = static_cast<std::uint32_t>(a.vertices.size());
  for (const auto& v : b.vertices) a.vertices.push_back(v + offset);
  for (const auto& [i, j, k] : b.triangles) a.triangles.push_back({i + base, j + base, k + base});
  return a;
}

TriangleMesh flipped(TriangleMesh mesh) {
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

TEST(MeshTopology, TetrahedronIsAClosedOrientedManifoldOfGenusZero) {
  const auto report = analyseTopology(tetrahedron());
  EXPECT_EQ(report.vertices, 4u);
  EXPECT_EQ(report.edges, 6u);
  EXPECT_EQ(report.faces, 4u);
  EXPECT_EQ(report.components, 1u);
  EXPECT_EQ(report.eulerCharacteristic, 2);
  EXPECT_TRUE(report.closedOrientedManifold());
  EXPECT_EQ(report.describe(), "closed oriented 2-manifold, genus 0");
}

TEST(MeshTopology, IcosphereIsAClosedOrientedManifoldOfGenusZero) {
  const auto report = analyseTopology(icosphere(3));
  EXPECT_EQ(report.vertices, 642u);
  EXPECT_EQ(report.edges, 1920u);
  EXPECT_EQ(report.faces, 1280u);
  EXPECT_EQ(report.eulerCharacteristic, 2);
  EXPECT_TRUE(report.closedOrientedManifold()) << report.describe();
}

TEST(MeshTopology, TorusHasGenusOne) {
  const auto report = analyseTopology(torus(12, 8));
  EXPECT_EQ(report.eulerCharacteristic, 0);
  EXPECT_EQ(report.describe(), "closed oriented 2-manifold, genus 1");
}

TEST(MeshTopology, RemovingAFaceLeavesThreeBoundaryEdges) {
  auto mesh = icosphere(2);
  mesh.triangles.erase(mesh.triangles.begin() + 17);
  const auto report = analyseTopology(mesh);
  EXPECT_EQ(report.boundaryEdges, 3u);
  EXPECT_EQ(report.nonManifoldEdges + report.nonManifoldVertices + report.inconsistentEdges, 0u);
  EXPECT_EQ(report.eulerCharacteristic, 1);
  EXPECT_FALSE(report.closedOrientedManifold());
  EXPECT_EQ(report.describe(), "3 boundary edges");
}

TEST(MeshTopology, FlippingAFaceMakesItsThreeEdgesInconsistent) {
  auto mesh = icosphere(2);
  std::swap(mesh.triangles[40][0], mesh.triangles[40][1]);
  const auto report = analyseTopology(mesh);
  EXPECT_EQ(report.inconsistentEdges, 3u);
  EXPECT_EQ(report.boundaryEdges + report.nonManifoldEdges + report.nonManifoldVertices, 0u);
  EXPECT_FALSE(report.closedOrientedManifold());
  EXPECT_EQ(report.describe(), "3 inconsistently oriented edges");
}

TEST(MeshTopology, ThirdFaceOnAnEdgeMakesItNonManifold) {
  auto mesh = tetrahedron();
  mesh.vertices.emplace_back(1, 1, -1);
  mesh.triangles.push_back({0, 1, 4});  // a fin on edge 0-1
  const auto report = analyseTopology(mesh);
  EXPECT_EQ(report.nonManifoldEdges, 1u);
  EXPECT_EQ(report.boundaryEdges, 2u);        // the fin's free edges
  EXPECT_EQ(report.nonManifoldVertices, 0u);  // around 0 and 1 the faces still hang together
  EXPECT_FALSE(report.closedOrientedManifold());
  EXPECT_EQ(report.describe(), "2 boundary edges, 1 non-manifold edge");
}

TEST(MeshTopology, TwoTetrahedraSharingOneCornerMakeANonManifoldVertex) {
  auto mesh = tetrahedron();
  // A second tetrahedron mirrored through the origin, its corner 0 being the first one's.
  mesh.vertices.insert(mesh.vertices.end(), {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}});
  for (auto t : tetrahedron().triangles) {
    for (auto& v : t) v = v == 0 ? 0 : v + 3;
    std::swap(t[1], t[2]);  // mirroring turns it inside out; turn it back
    mesh.triangles.push_back(t);
  }
  const auto report = analyseTopology(mesh);
  EXPECT_EQ(report.nonManifoldVertices, 1u);
  EXPECT_EQ(report.boundaryEdges + report.nonManifoldEdges + report.inconsistentEdges, 0u);
  EXPECT_EQ(report.components, 1u);  // they do touch
  EXPECT_EQ(report.eulerCharacteristic, 7 - 12 + 8);
  EXPECT_FALSE(report.closedOrientedManifold());
  EXPECT_EQ(report.describe(), "1 non-manifold vertex");
  EXPECT_GT(enclosedVolume(mesh), 0.0);
}

TEST(MeshTopology, BowTieOfTwoOpenFansIsANonManifoldVertex) {
  const TriangleMesh mesh{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 3, 4}}};
  const auto report = analyseTopology(mesh);
  EXPECT_EQ(report.nonManifoldVertices, 1u);
  EXPECT_EQ(report.boundaryEdges, 6u);
}

TEST(MeshTopology, SeparateSurfacesAreSeparateComponents) {
  const auto mesh = merged(tetrahedron(), icosphere(1), Vector3f(5, 0, 0));
  const auto report = analyseTopology(mesh);
  EXPECT_EQ(report.components, 2u);
  EXPECT_EQ(report.eulerCharacteristic, 4);
  EXPECT_TRUE(report.closedOrientedManifold());
  EXPECT_EQ(report.describe(), "closed oriented 2-manifold, genus 0 in all, 2 components");
}

TEST(MeshTopology, RepeatedIndexAndZeroAreaFacesAreDegenerate) {
  auto mesh = tetrahedron();
  mesh.triangles.push_back({1, 1, 2});
  const auto repeated = analyseTopology(mesh);
  EXPECT_EQ(repeated.degenerateFaces, 1u);
  EXPECT_EQ(repeated.edges, 6u);  // a repeated-index face adds no edge
  EXPECT_FALSE(repeated.closedOrientedManifold());

  auto collinear = tetrahedron();
  collinear.vertices[3] = {2, 0, 0};  // on the line of edge 0-1: face 0-1-3 has no area
  const auto zero = analyseTopology(collinear);
  EXPECT_EQ(zero.degenerateFaces, 1u);
  EXPECT_EQ(zero.boundaryEdges + zero.nonManifoldEdges + zero.inconsistentEdges, 0u);
  EXPECT_EQ(zero.describe(), "1 degenerate face");
}

TEST(MeshTopology, EnclosedVolumeOfACubeIsSignedByOrientation) {
  EXPECT_NEAR(enclosedVolume(cube(10)), 1000.0, 1e-9);
  EXPECT_NEAR(enclosedVolume(flipped(cube(10))), -1000.0, 1e-9);
  // Closed: where the origin is does not matter.
  EXPECT_NEAR(enclosedVolume(merged(TriangleMesh{}, cube(10), Vector3f(-300, 1200, 50))), 1000.0, 1e-6);
  EXPECT_TRUE(analyseTopology(cube(10)).closedOrientedManifold());
}

TEST(MeshTopology, EnclosedVolumeOfAnIcosphereApproachesTheBall) {
  const double volume = enclosedVolume(icosphere(5));
  EXPECT_LT(volume, 4.0 / 3.0 * std::numbers::pi);  // inscribed
  EXPECT_GT(volume, 0.99 * 4.0 / 3.0 * std::numbers::pi);
}

TEST(MeshTopology, ShippedBodyIsAClosedOrientedManifoldOfGenusZero) {
  const auto path = fs::path(SCANSTATION_SOURCE_DIR) / "tests/data/bodies/mh_male_average/body.obj";
  const auto mesh = readObj(path);
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
  const auto report = analyseTopology(*mesh);
  EXPECT_TRUE(report.closedOrientedManifold()) << report.describe();
  EXPECT_EQ(report.eulerCharacteristic, 2);
  EXPECT_EQ(report.components, 1u);
  // As its body.json records.
  EXPECT_EQ(report.vertices, 13380u);
  EXPECT_EQ(report.faces, 26756u);
  EXPECT_EQ(report.edges, 40134u);
  EXPECT_NEAR(enclosedVolume(*mesh) / 1e6, 65.278, 0.01);  // litres
}

}  // namespace
}  // namespace scanstation
