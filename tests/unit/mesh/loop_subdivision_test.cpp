#include "scanstation/mesh/loop_subdivision.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

#include "scanstation/mesh/mesh_topology.hpp"

#include "test_meshes.hpp"
#include "tube_mesh.hpp"

namespace scanstation {
namespace {

using Eigen::Vector3f;
using test::icosphere;
using test::openTube;
using Edge = std::pair<std::uint32_t, std::uint32_t>;

std::vector<Edge> boundaryEdges(const TriangleMesh& mesh) {
  std::map<Edge, int> faces;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++faces[std::minmax(t[k], t[(k + 1) % 3])];
  }
  std::vector<Edge> boundary;
  for (const auto& [edge, count] : faces) {
    if (count == 1) boundary.push_back(edge);
  }
  return boundary;
}

// Connected pieces of the boundary edges: on an edge-manifold mesh, its boundary loops.
std::size_t boundaryLoops(const TriangleMesh& mesh) {
  std::vector<std::uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v];
    return v;
  };
  std::map<std::uint32_t, bool> onBoundary;
  for (const auto& [a, b] : boundaryEdges(mesh)) {
    parent[find(a)] = find(b);
    onBoundary[a] = onBoundary[b] = true;
  }
  std::size_t loops = 0;
  for (const auto& [v, _] : onBoundary) loops += find(v) == v;
  return loops;
}

float distanceToSegment(const Vector3f& p, const Vector3f& a, const Vector3f& b) {
  const float t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0f, 1.0f);
  return (p - (a + t * (b - a))).norm();
}

float distanceToPolyline(const Vector3f& p, const TriangleMesh& mesh, const std::vector<Edge>& edges) {
  float nearest = std::numeric_limits<float>::infinity();
  for (const auto& [a, b] : edges) nearest = std::min(nearest, distanceToSegment(p, mesh.vertices[a], mesh.vertices[b]));
  return nearest;
}

// (max - min) / mean of the distances from the origin of the surface, sampled at its vertices and
// its triangles' centroids (the vertices alone of an icosahedron lie on the sphere already).
double radiusSpread(const TriangleMesh& mesh) {
  std::vector<double> radii;
  for (const auto& v : mesh.vertices) radii.push_back(v.norm());
  for (const auto& t : mesh.triangles)
    radii.push_back(((mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3).norm());
  const auto [lo, hi] = std::ranges::minmax(radii);
  return (hi - lo) / (std::accumulate(radii.begin(), radii.end(), 0.0) / double(radii.size()));
}

TEST(LoopSubdivision, QuadruplesTrianglesPerLevelAndStaysAClosedManifold) {
  const TriangleMesh ico = icosphere(0);
  for (int levels = 0; levels <= 3; ++levels) {
    const auto fine = loopSubdivide(ico, levels);
    ASSERT_TRUE(fine) << fine.error().message;
    EXPECT_EQ(fine->mesh.triangles.size(), 20u << (2 * levels));
    const auto topology = analyseTopology(fine->mesh);
    EXPECT_TRUE(topology.closedOrientedManifold()) << topology.describe();
    EXPECT_EQ(topology.eulerCharacteristic, 2);
    EXPECT_GT(enclosedVolume(fine->mesh), 0);  // still facing outwards
  }
}

TEST(LoopSubdivision, ClosedIcosahedronConvergesTowardASphere) {
  // Loop's limit of an icosahedron is round to about 1 % (it is not exactly a sphere); the
  // icosahedron itself spreads 23 % between its corners and its faces' centres.
  const double coarse = radiusSpread(icosphere(0));
  double previous = coarse;
  for (int levels = 1; levels <= 4; ++levels) {
    const auto fine = loopSubdivide(icosphere(0), levels);
    ASSERT_TRUE(fine) << fine.error().message;
    const double spread = radiusSpread(fine->mesh);
    EXPECT_LT(spread, previous) << "level " << levels;
    previous = spread;
  }
  EXPECT_LT(previous, 0.015);
  EXPECT_LT(previous, coarse / 10);
}

class LoopSubdivisionOfATube : public testing::TestWithParam<LoopBoundaryRule> {};

TEST_P(LoopSubdivisionOfATube, KeepsTheHemWhereItWas) {
  const TriangleMesh tube = openTube({.around = 48, .rings = 12});
  const std::vector<Edge> hem = boundaryEdges(tube);
  const auto fine = loopSubdivide(tube, 2, GetParam());
  ASSERT_TRUE(fine) << fine.error().message;

  // Old boundary vertices do not move.
  for (const auto& [a, b] : hem) {
    EXPECT_EQ(fine->mesh.vertices[a], tube.vertices[a]);
    EXPECT_EQ(fine->mesh.vertices[b], tube.vertices[b]);
  }
  // New ones lie in the hem's plane and on (within 0.5 mm of) its polyline; the midpoint rule
  // keeps them exactly on it.
  const std::vector<Edge> fineHem = boundaryEdges(fine->mesh);
  EXPECT_EQ(fineHem.size(), 4 * hem.size());
  const float onPolyline = GetParam() == LoopBoundaryRule::Midpoint ? 1e-3f : 0.5f;
  for (const auto& [a, b] : fineHem) {
    for (auto v : {a, b}) {
      const Vector3f& p = fine->mesh.vertices[v];
      EXPECT_TRUE(p.y() == 0 || p.y() == 400) << "vertex " << v << " at height " << p.y();
      EXPECT_LT(distanceToPolyline(p, tube, hem), onPolyline) << "vertex " << v;
    }
  }
  const auto topology = analyseTopology(fine->mesh);
  EXPECT_EQ(topology.nonManifoldEdges, 0u);
  EXPECT_EQ(topology.nonManifoldVertices, 0u);
  EXPECT_EQ(topology.inconsistentEdges, 0u);
  EXPECT_EQ(topology.degenerateFaces, 0u);
  EXPECT_EQ(boundaryLoops(fine->mesh), 2u);
}

INSTANTIATE_TEST_SUITE_P(BoundaryRules, LoopSubdivisionOfATube,
                         testing::Values(LoopBoundaryRule::Midpoint, LoopBoundaryRule::FourPoint));

// A flat 6 x 6 grid of unit squares, each cut along the same diagonal: every interior vertex has
// valence 6 and a symmetric ring, so Loop moves nothing and every child lies in its parent.
TriangleMesh flatGrid() {
  TriangleMesh mesh;
  constexpr std::uint32_t n = 6;
  for (std::uint32_t y = 0; y <= n; ++y) {
    for (std::uint32_t x = 0; x <= n; ++x) mesh.vertices.emplace_back(float(x), float(y), 0);
  }
  const auto at = [](std::uint32_t x, std::uint32_t y) { return y * (n + 1) + x; };
  for (std::uint32_t y = 0; y < n; ++y) {
    for (std::uint32_t x = 0; x < n; ++x) {
      mesh.triangles.push_back({at(x, y), at(x + 1, y), at(x + 1, y + 1)});
      mesh.triangles.push_back({at(x, y), at(x + 1, y + 1), at(x, y + 1)});
    }
  }
  return mesh;
}

bool inside(const Vector3f& p, const TriangleMesh& mesh, const std::array<std::uint32_t, 3>& t) {
  for (int k = 0; k < 3; ++k) {
    const Vector3f& a = mesh.vertices[t[k]];
    const Vector3f& b = mesh.vertices[t[(k + 1) % 3]];
    if ((b - a).cross(p - a).z() < -1e-5f) return false;
  }
  return true;
}

TEST(LoopSubdivision, EachNewTriangleKnowsTheTriangleItCameFrom) {
  const TriangleMesh grid = flatGrid();
  const auto fine = loopSubdivide(grid, 2);
  ASSERT_TRUE(fine) << fine.error().message;
  ASSERT_EQ(fine->faceOrigin.size(), fine->mesh.triangles.size());
  std::vector<int> children(grid.triangles.size(), 0);
  for (std::size_t f = 0; f < fine->mesh.triangles.size(); ++f) {
    const auto& t = fine->mesh.triangles[f];
    const Vector3f centroid = (fine->mesh.vertices[t[0]] + fine->mesh.vertices[t[1]] + fine->mesh.vertices[t[2]]) / 3;
    const std::uint32_t origin = fine->faceOrigin[f];
    ASSERT_LT(origin, grid.triangles.size());
    EXPECT_TRUE(inside(centroid, grid, grid.triangles[origin])) << "triangle " << f << " from " << origin;
    ++children[origin];
  }
  EXPECT_TRUE(std::ranges::all_of(children, [](int n) { return n == 16; }));
}

TEST(LoopSubdivision, LevelZeroAndAMeshWithoutTrianglesComeBackAsTheyAre) {
  const TriangleMesh grid = flatGrid();
  const auto same = loopSubdivide(grid, 0);
  ASSERT_TRUE(same) << same.error().message;
  EXPECT_EQ(same->mesh.vertices, grid.vertices);
  EXPECT_EQ(same->mesh.triangles, grid.triangles);
  EXPECT_EQ(same->faceOrigin[71], 71u);
  TriangleMesh points;
  points.vertices = {{1, 2, 3}};
  const auto none = loopSubdivide(points, 2);
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_EQ(none->mesh.vertices, points.vertices);
  EXPECT_TRUE(none->mesh.triangles.empty());
}

void expectRejected(const TriangleMesh& mesh, int levels, const std::string& words) {
  const auto fine = loopSubdivide(mesh, levels);
  ASSERT_FALSE(fine);
  EXPECT_EQ(fine.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(fine.error().message.find(words), std::string::npos) << fine.error().message;
}

TEST(LoopSubdivision, RejectsNonManifoldAndDegenerateInputWithAClearMessage) {
  const TriangleMesh grid = flatGrid();
  expectRejected(grid, -1, "levels must be >= 0");
  expectRejected(grid, 16, "too many to index");
  TriangleMesh fin = grid;  // a third triangle on the edge 0-1
  fin.vertices.emplace_back(0.5f, 0, 1);
  fin.triangles.push_back({0, 1, std::uint32_t(fin.vertices.size() - 1)});
  fin.triangles.push_back({1, 0, std::uint32_t(fin.vertices.size() - 1)});
  expectRejected(fin, 1, "shared by 3 triangles");
  TriangleMesh repeated = grid;
  repeated.triangles[4] = {3, 9, 3};
  expectRejected(repeated, 1, "triangle 4 repeats vertex 3");
  TriangleMesh outOfRange = grid;
  outOfRange.triangles[2][2] = 100;
  expectRejected(outOfRange, 1, "refers to vertex 100");
  TriangleMesh notFinite = grid;
  notFinite.vertices[3].x() = std::numeric_limits<float>::infinity();
  expectRejected(notFinite, 1, "non-finite");
  // Two closed icosahedra touching at one vertex: each edge has two triangles, but the shared
  // vertex has two fans.
  const TriangleMesh ico = icosphere(0);
  TriangleMesh pinched = ico;
  const auto offset = std::uint32_t(ico.vertices.size());
  const Vector3f shift = ico.vertices[0] - ico.vertices[2];  // the copy's vertex 2 onto vertex 0
  for (const auto& v : ico.vertices) pinched.vertices.push_back(v + shift);
  for (auto t : ico.triangles) {
    for (auto& i : t) i = i == 2 ? 0 : i + offset;
    pinched.triangles.push_back(t);
  }
  expectRejected(pinched, 1, "do not form one fan");
}

}  // namespace
}  // namespace scanstation
