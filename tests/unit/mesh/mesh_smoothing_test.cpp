#include "scanstation/mesh/mesh_smoothing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "tube_mesh.hpp"

namespace scanstation {
namespace {

using test::girthAt;
using test::openTube;
using test::TubeShape;

constexpr float kMidHeight = 205;  // between two rows of the default tube's vertices

// RMS distance from the tube's true radius, over all vertices.
double radialRms(const TriangleMesh& mesh, float radius) {
  double sum = 0;
  for (const auto& v : mesh.vertices) sum += std::pow(std::hypot(v.x(), v.z()) - radius, 2);
  return std::sqrt(sum / double(mesh.vertices.size()));
}

// The plain Laplacian (every non-boundary vertex to its neighbours' mean) that HC improves on:
// the contrast that shows the girth test can fail.
void plainLaplacian(TriangleMesh& mesh, int iterations) {
  std::vector<std::vector<std::uint32_t>> neighbours(mesh.vertices.size());
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) neighbours[t[k]].push_back(t[(k + 1) % 3]), neighbours[t[(k + 1) % 3]].push_back(t[k]);
  }
  for (int i = 0; i < iterations; ++i) {
    const auto previous = mesh.vertices;
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      const float y = previous[v].y();
      if (y == 0 || y == 400) continue;  // the default tube's boundary rows
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (auto j : neighbours[v]) sum += previous[j];  // each neighbour twice: the mean is the same
      mesh.vertices[v] = sum / float(neighbours[v].size());
    }
  }
}

TEST(MeshSmoothing, HcKeepsANoisySleevesGirthWhileRemovingItsNoise) {
  TriangleMesh mesh = openTube({.radialNoiseMm = 0.5f});
  ASSERT_GE(mesh.triangles.size(), 5000u);
  const double noisyGirth = girthAt(mesh, kMidHeight);
  const double trueGirth = 2 * std::numbers::pi * 150;
  const double noisyRms = radialRms(mesh, 150);

  const auto report = smoothMesh(mesh, {.iterations = 10});
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->fixedVertices, 2u * 96u);  // the two boundary rows
  EXPECT_EQ(report->movableVertices, 39u * 96u);
  EXPECT_LT(std::abs(girthAt(mesh, kMidHeight) - noisyGirth) / noisyGirth, 0.005);
  EXPECT_LT(std::abs(girthAt(mesh, kMidHeight) - trueGirth) / trueGirth, 0.005);
  EXPECT_LT(radialRms(mesh, 150), 0.6 * noisyRms);
}

TEST(MeshSmoothing, PlainLaplacianShrinksTheSameSleeve) {
  TriangleMesh mesh = openTube({.radialNoiseMm = 0.5f});
  const double noisyGirth = girthAt(mesh, kMidHeight);
  plainLaplacian(mesh, 10);
  EXPECT_LT(girthAt(mesh, kMidHeight), noisyGirth * (1 - 0.01));
}

TEST(MeshSmoothing, BoundaryAndMaskedVerticesStayExactlyPut) {
  const TriangleMesh input = openTube({.radialNoiseMm = 1.0f});
  TriangleMesh mesh = input;
  SmoothingOptions options;
  options.fixed.assign(mesh.vertices.size(), false);
  for (std::uint32_t i = 0; i < 96; ++i) options.fixed[20 * 96 + i] = true;  // a pinned row at mid-height
  const auto report = smoothMesh(mesh, options);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->fixedVertices, 3u * 96u);
  EXPECT_GT(report->maxDisplacementMm, 0.1f);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const std::size_t row = v / 96;
    if (row == 0 || row == 20 || row == 40) {
      EXPECT_EQ(mesh.vertices[v], input.vertices[v]) << "vertex " << v;
    }
  }
  EXPECT_NE(mesh.vertices[10 * 96], input.vertices[10 * 96]);
}

TEST(MeshSmoothing, AlphaPullsTowardTheInput) {
  // alpha = 1 measures each push-back from the input rather than from the last iteration, so over
  // many iterations the vertices drift less far from where they started.
  const TriangleMesh input = openTube({.radialNoiseMm = 1.0f});
  TriangleMesh followLast = input, pullToInput = input;
  const auto last = smoothMesh(followLast, {.iterations = 20, .alpha = 0});
  const auto pulled = smoothMesh(pullToInput, {.iterations = 20, .alpha = 1});
  ASSERT_TRUE(last && pulled);
  EXPECT_LT(radialRms(pullToInput, 150), radialRms(input, 150));  // still smooths
  EXPECT_LT(pulled->maxDisplacementMm, 0.9f * last->maxDisplacementMm);
}

TEST(MeshSmoothing, MeshWithoutTrianglesIsANoOp) {
  TriangleMesh mesh;
  mesh.vertices = {{1, 2, 3}};
  const auto report = smoothMesh(mesh);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->movableVertices, 0u);
  EXPECT_EQ(mesh.vertices[0], Eigen::Vector3f(1, 2, 3));
}

// Each bad input fails with InvalidInput, a message naming the problem, and the mesh untouched.
void expectRejected(TriangleMesh mesh, const SmoothingOptions& options, const std::string& words) {
  const TriangleMesh before = mesh;
  const auto report = smoothMesh(mesh, options);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(report.error().message.find(words), std::string::npos) << report.error().message;
  // Bitwise, so that a NaN left where it was counts as untouched.
  ASSERT_EQ(mesh.vertices.size(), before.vertices.size());
  EXPECT_EQ(std::memcmp(mesh.vertices.data(), before.vertices.data(), mesh.vertices.size() * sizeof(Eigen::Vector3f)), 0);
}

TEST(MeshSmoothing, RejectsInvalidInputWithAClearMessage) {
  const TriangleMesh tube = openTube({.around = 8, .rings = 4});
  TriangleMesh outOfRange = tube;
  outOfRange.triangles[3][1] = 9999;
  expectRejected(outOfRange, {}, "refers to vertex 9999");
  TriangleMesh notFinite = tube;
  notFinite.vertices[12].y() = std::numeric_limits<float>::quiet_NaN();
  expectRejected(notFinite, {}, "vertex 12 has a non-finite coordinate");
  TriangleMesh repeated = tube;
  repeated.triangles[5] = {7, 7, 8};
  expectRejected(repeated, {}, "triangle 5 repeats vertex 7");
  TriangleMesh fin = tube;  // a third triangle on edge 9-17
  fin.vertices.emplace_back(0, 0, 0);
  fin.triangles.push_back({9, 17, std::uint32_t(fin.vertices.size() - 1)});
  expectRejected(fin, {}, "shared by 3 triangles");
  expectRejected(tube, {.iterations = -1}, "iterations");
  expectRejected(tube, {.alpha = 1.5f}, "alpha");
  expectRejected(tube, {.beta = std::numeric_limits<float>::quiet_NaN()}, "beta");
  expectRejected(tube, {.fixed = std::vector<bool>(3, true)}, "3 flags for 40 vertices");
}

}  // namespace
}  // namespace scanstation
