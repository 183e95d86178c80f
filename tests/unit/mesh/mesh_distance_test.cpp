#include "scanstation/mesh/mesh_distance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numeric>
#include <random>
#include <thread>
#include <utility>
#include <vector>

#include "scanstation/io/mesh_obj.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3f;

const fs::path kBodyPath =
    fs::path(SCANSTATION_SOURCE_DIR) / "tests" / "data" / "bodies" / "mh_male_average" / "body.obj";

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

void expectNear(const Vector3f& actual, const Vector3f& expected, float tolerance) {
  EXPECT_LE((actual - expected).norm(), tolerance)
      << "actual (" << actual.transpose() << "), expected (" << expected.transpose() << ")";
}

// ---- closestPointOnTriangle -------------------------------------------------------------

// The right triangle in the z = 0 plane; its Voronoi regions are easy to reason about.
const Vector3f kA{0, 0, 0};
const Vector3f kB{1, 0, 0};
const Vector3f kC{0, 1, 0};

TEST(ClosestPointOnTriangle, CornerRegions) {
  expectNear(closestPointOnTriangle({-1, -1, 0.5f}, kA, kB, kC), kA, 0);
  expectNear(closestPointOnTriangle({-0.1f, -3, 0}, kA, kB, kC), kA, 0);
  expectNear(closestPointOnTriangle({2, -0.5f, -1}, kA, kB, kC), kB, 0);
  expectNear(closestPointOnTriangle({3, 1, 0}, kA, kB, kC), kB, 0);
  expectNear(closestPointOnTriangle({-0.5f, 2, 1}, kA, kB, kC), kC, 0);
  expectNear(closestPointOnTriangle({0.5f, 4, -2}, kA, kB, kC), kC, 0);
  // On the corners themselves.
  expectNear(closestPointOnTriangle(kB, kA, kB, kC), kB, 0);
}

TEST(ClosestPointOnTriangle, EdgeRegions) {
  expectNear(closestPointOnTriangle({0.5f, -1, 0.3f}, kA, kB, kC), {0.5f, 0, 0}, 1e-7f);     // ab
  expectNear(closestPointOnTriangle({-1, 0.3f, -2}, kA, kB, kC), {0, 0.3f, 0}, 1e-7f);       // ca
  expectNear(closestPointOnTriangle({1, 1, 0.5f}, kA, kB, kC), {0.5f, 0.5f, 0}, 1e-7f);      // bc
  expectNear(closestPointOnTriangle({0.9f, 0.7f, -4}, kA, kB, kC), {0.6f, 0.4f, 0}, 1e-6f);  // bc
  // Just outside an edge, in the plane.
  expectNear(closestPointOnTriangle({0.25f, -1e-3f, 0}, kA, kB, kC), {0.25f, 0, 0}, 1e-7f);
}

TEST(ClosestPointOnTriangle, FaceInteriorAboveAndBelowThePlane) {
  expectNear(closestPointOnTriangle({0.2f, 0.3f, 5}, kA, kB, kC), {0.2f, 0.3f, 0}, 1e-6f);
  expectNear(closestPointOnTriangle({0.2f, 0.3f, -5}, kA, kB, kC), {0.2f, 0.3f, 0}, 1e-6f);
  expectNear(closestPointOnTriangle({0.2f, 0.3f, 0}, kA, kB, kC), {0.2f, 0.3f, 0}, 1e-7f);
  expectNear(closestPointOnTriangle({0.01f, 0.01f, 1e-3f}, kA, kB, kC), {0.01f, 0.01f, 0}, 1e-7f);
}

TEST(ClosestPointOnTriangle, DoesNotDependOnCornerOrder) {
  const Vector3f a{10, -3, 2}, b{14, 1, -1}, c{9, 5, 6};
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-20, 20);
  for (int i = 0; i < 200; ++i) {
    const Vector3f p{u(rng), u(rng), u(rng)};
    const Vector3f q = closestPointOnTriangle(p, a, b, c);
    expectNear(closestPointOnTriangle(p, b, c, a), q, 1e-4f);
    expectNear(closestPointOnTriangle(p, c, b, a), q, 1e-4f);
  }
}

// For random triangles and points: the answer lies on the triangle and no point of a dense
// sampling of the triangle is nearer.
TEST(ClosestPointOnTriangle, NoSampledPointOfTheTriangleIsNearer) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-10, 10);
  constexpr int kSteps = 60;
  for (int trial = 0; trial < 100; ++trial) {
    const Vector3f a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)}, c{u(rng), u(rng), u(rng)};
    const Vector3f p{2 * u(rng), 2 * u(rng), 2 * u(rng)};
    const Vector3f q = closestPointOnTriangle(p, a, b, c);
    ASSERT_TRUE(q.allFinite());
    // On the triangle: in its plane, with barycentric coordinates in [0, 1].
    const Vector3f n = (b - a).cross(c - a);
    EXPECT_LE(std::abs(n.normalized().dot(q - a)), 1e-4f);
    const float area2 = n.squaredNorm();
    const float v = (q - a).cross(c - a).dot(n) / area2;
    const float w = (b - a).cross(q - a).dot(n) / area2;
    EXPECT_GE(v, -1e-5f);
    EXPECT_GE(w, -1e-5f);
    EXPECT_LE(v + w, 1 + 1e-5f);
    const float d = (q - p).norm();
    float sampled = std::numeric_limits<float>::infinity();
    for (int i = 0; i <= kSteps; ++i) {
      for (int j = 0; i + j <= kSteps; ++j) {
        const Vector3f s = a + (float(i) / kSteps) * (b - a) + (float(j) / kSteps) * (c - a);
        sampled = std::min(sampled, (s - p).norm());
      }
    }
    EXPECT_LE(d, sampled + 1e-4f);
    // The sampling is 1/60 of the edges apart: the true minimum is not far below it.
    EXPECT_GE(d, sampled - 0.5f);
  }
}

TEST(ClosestPointOnTriangle, DegenerateTrianglesGiveFiniteExactAnswers) {
  // All three corners at one point.
  const Vector3f o{1, 2, 3};
  expectNear(closestPointOnTriangle({5, 5, 5}, o, o, o), o, 0);
  expectNear(closestPointOnTriangle(o, o, o, o), o, 0);

  // Two coincident corners: the segment from (0,0,0) to (2,0,0), in every corner order.
  const Vector3f s0{0, 0, 0}, s1{2, 0, 0};
  for (const auto& [a, b, c] : {std::array{s0, s0, s1}, std::array{s0, s1, s0}, std::array{s1, s0, s0}}) {
    expectNear(closestPointOnTriangle({1.5f, 1, 0}, a, b, c), {1.5f, 0, 0}, 1e-6f);
    expectNear(closestPointOnTriangle({0.5f, -1, 3}, a, b, c), {0.5f, 0, 0}, 1e-6f);
    expectNear(closestPointOnTriangle({-1, 1, 1}, a, b, c), s0, 1e-6f);
    expectNear(closestPointOnTriangle({3, 1, 1}, a, b, c), s1, 1e-6f);
  }

  // Three distinct collinear corners, the middle one listed last.
  const Vector3f m{1, 0, 0};
  for (const auto& [a, b, c] : {std::array{s0, s1, m}, std::array{m, s0, s1}, std::array{s1, m, s0}}) {
    expectNear(closestPointOnTriangle({1.5f, 1, 0}, a, b, c), {1.5f, 0, 0}, 1e-6f);
    expectNear(closestPointOnTriangle({0.25f, 0, -2}, a, b, c), {0.25f, 0, 0}, 1e-6f);
    expectNear(closestPointOnTriangle({-3, 0, 0}, a, b, c), s0, 1e-6f);
  }

  // A sliver (1e-9 thick): finite and within its thickness of the segment's answer.
  const Vector3f q = closestPointOnTriangle({0.7f, 0.3f, 0.2f}, s0, s1, {1, 1e-9f, 0});
  ASSERT_TRUE(q.allFinite());
  expectNear(q, {0.7f, 0, 0}, 1e-6f);

  // Random points against random degenerate triangles: never NaN.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-5, 5);
  for (int i = 0; i < 1000; ++i) {
    const Vector3f a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
    const float t = u(rng);
    const Vector3f p{u(rng), u(rng), u(rng)};
    ASSERT_TRUE(closestPointOnTriangle(p, a, b, a + t * (b - a)).allFinite());
    ASSERT_TRUE(closestPointOnTriangle(p, a, a, b).allFinite());
    ASSERT_TRUE(closestPointOnTriangle(p, a, b, b).allFinite());
  }
}

// ---- MeshDistanceQuery ------------------------------------------------------------------

TriangleMesh unitCube() {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) mesh.vertices.emplace_back(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1));
  // Two triangles per face; corner index bits are x, y, z.
  mesh.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},   // z = 0, z = 1
                    {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},   // y = 0, y = 1
                    {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};  // x = 0, x = 1
  return mesh;
}

// The exact distance from p to the surface of the unit cube.
float cubeDistance(const Vector3f& p) {
  const Vector3f outside = (-p).cwiseMax(p - Vector3f::Ones()).cwiseMax(0);
  if (outside.squaredNorm() > 0) return outside.norm();
  return std::min(p.minCoeff(), (Vector3f::Ones() - p).minCoeff());
}

TEST(MeshDistanceQuery, UnitCubeDistancesAreExact) {
  auto query = MeshDistanceQuery::create(unitCube());
  ASSERT_TRUE(query) << query.error().message;

  const auto top = query->closest({0.5f, 0.5f, 3});
  expectNear(top.point, {0.5f, 0.5f, 1}, 1e-7f);
  EXPECT_FLOAT_EQ(top.distance, 2);
  EXPECT_TRUE(top.triangle == 2 || top.triangle == 3) << top.triangle;
  const auto corner = query->closest({2, 2, 2});
  expectNear(corner.point, {1, 1, 1}, 1e-7f);
  EXPECT_FLOAT_EQ(corner.distance, std::sqrt(3.f));
  const auto edge = query->closest({-1, 0.25f, -1});
  expectNear(edge.point, {0, 0.25f, 0}, 1e-7f);
  EXPECT_FLOAT_EQ(edge.distance, std::sqrt(2.f));
  const auto inside = query->closest({0.5f, 0.5f, 0.9f});
  expectNear(inside.point, {0.5f, 0.5f, 1}, 1e-6f);
  EXPECT_NEAR(inside.distance, 0.1f, 1e-6f);
  EXPECT_EQ(query->distance({0.3f, 0, 0.6f}), 0);

  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 2);
  for (int i = 0; i < 20000; ++i) {
    const Vector3f p{u(rng), u(rng), u(rng)};
    const auto c = query->closest(p);
    ASSERT_LT(c.triangle, 12u);
    EXPECT_NEAR(c.distance, cubeDistance(p), 2e-6f) << "at " << p.transpose();
    EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-6f);
    EXPECT_NEAR(cubeDistance(c.point), 0, 1e-6f);
  }
}

// A sphere of radius `r` about the origin: a cube's faces divided into n x n squares, two
// triangles each, their corners pushed out onto the sphere.
TriangleMesh cubeSphere(float r, int n) {
  TriangleMesh mesh;
  for (int axis = 0; axis < 3; ++axis) {
    for (float side : {-1.f, 1.f}) {
      const auto base = std::uint32_t(mesh.vertices.size());
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          Vector3f v;
          v[axis] = side;
          v[(axis + 1) % 3] = -1 + 2 * float(i) / float(n);
          v[(axis + 2) % 3] = -1 + 2 * float(j) / float(n);
          mesh.vertices.push_back(r * v.normalized());
        }
      }
      const auto at = [&](int i, int j) { return base + std::uint32_t(i * (n + 1) + j); };
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
          mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
      }
    }
  }
  return mesh;
}

TEST(MeshDistanceQuery, TessellatedSphereDistanceIsRadialWithinTheTessellationError) {
  constexpr float kRadius = 100;
  const TriangleMesh sphere = cubeSphere(kRadius, 48);
  // The mesh lies between the sphere and the sphere shrunk by `sagitta` (each triangle's
  // plane is no nearer the centre than R - sagitta), and it encloses the centre, so it is
  // within `sagitta` of the sphere both ways (Hausdorff): distances to the two differ by no more.
  float nearestPlane = kRadius;
  for (const auto& t : sphere.triangles) {
    const Vector3f& a = sphere.vertices[t[0]];
    const Vector3f n = (sphere.vertices[t[1]] - a).cross(sphere.vertices[t[2]] - a).normalized();
    nearestPlane = std::min(nearestPlane, std::abs(n.dot(a)));
  }
  const float sagitta = kRadius - nearestPlane;
  std::printf("[          ] sphere R=%g mm, %zu triangles, tessellation error <= %.4f mm\n", double(kRadius),
              sphere.triangles.size(), double(sagitta));
  ASSERT_GT(sagitta, 0);
  ASSERT_LT(sagitta, 0.2f);
  const float tolerance = sagitta + 2e-4f;  // plus float rounding at 100 mm

  auto query = MeshDistanceQuery::create(sphere);
  ASSERT_TRUE(query) << query.error().message;
  std::mt19937 rng(5);
  std::normal_distribution<float> gauss;
  std::uniform_real_distribution<float> radius(0, 250);
  float worst = 0;
  for (int i = 0; i < 20000; ++i) {
    Vector3f direction{gauss(rng), gauss(rng), gauss(rng)};
    if (direction.norm() < 1e-3f) continue;
    // A quarter within 1 mm of the surface, the rest anywhere from the centre to 2.5 R.
    const float r = (i % 4 == 0) ? kRadius + 2 * (radius(rng) / 250 - 0.5f) : radius(rng);
    const Vector3f p = r * direction.normalized();
    const auto c = query->closest(p);
    const float expected = std::abs(p.norm() - kRadius);
    EXPECT_NEAR(c.distance, expected, tolerance) << "at r = " << p.norm();
    worst = std::max(worst, std::abs(c.distance - expected));
    // The answer is on the mesh: between the two spheres.
    EXPECT_LE(c.point.norm(), kRadius + 1e-3f);
    EXPECT_GE(c.point.norm(), kRadius - tolerance);
  }
  std::printf("[          ] worst |distance - |r - R|| = %.4f mm\n", double(worst));
}

// Random points near a mesh's surface: area-weighted on its triangles, then moved along the
// triangle's normal by up to `offset` either way.
std::vector<Vector3f> pointsNearSurface(const TriangleMesh& mesh, std::size_t count, float offset, std::uint32_t seed) {
  std::vector<double> cumulative;
  cumulative.reserve(mesh.triangles.size());
  double total = 0;
  for (const auto& t : mesh.triangles) {
    const Vector3f& a = mesh.vertices[t[0]];
    total += 0.5 * double((mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm());
    cumulative.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pick(0, total);
  std::uniform_real_distribution<float> unit(0, 1);
  std::uniform_real_distribution<float> along(-offset, offset);
  std::vector<Vector3f> points;
  points.reserve(count);
  while (points.size() < count) {
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), pick(rng));
    const auto index = std::min(std::size_t(it - cumulative.begin()), cumulative.size() - 1);
    const auto& t = mesh.triangles[index];
    const Vector3f& a = mesh.vertices[t[0]];
    const Vector3f& b = mesh.vertices[t[1]];
    const Vector3f& c = mesh.vertices[t[2]];
    const float s = std::sqrt(unit(rng));
    const float r = unit(rng);
    const Vector3f onSurface = (1 - s) * a + s * (1 - r) * b + s * r * c;
    const Vector3f n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;
    points.push_back(onSurface + along(rng) * n.normalized());
  }
  return points;
}

class BodyMeshTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto mesh = readObj(kBodyPath);
    ASSERT_TRUE(mesh) << mesh.error().message;
    body_ = new TriangleMesh(std::move(*mesh));
    auto query = MeshDistanceQuery::create(*body_);
    ASSERT_TRUE(query) << query.error().message;
    query_ = new MeshDistanceQuery(std::move(*query));
  }
  static void TearDownTestSuite() {
    delete query_;
    delete body_;
    query_ = nullptr;
    body_ = nullptr;
  }
  void SetUp() override {
    if (query_ == nullptr) GTEST_SKIP() << "the body mesh did not load";
  }

  static TriangleMesh* body_;
  static MeshDistanceQuery* query_;
};

TriangleMesh* BodyMeshTest::body_ = nullptr;
MeshDistanceQuery* BodyMeshTest::query_ = nullptr;

TEST_F(BodyMeshTest, AgreesWithBruteForceOverAllTriangles) {
  const TriangleMesh& mesh = *body_;
  // Half near the surface (within 10 mm), half anywhere in the box around the body and 200 mm beyond.
  std::vector<Vector3f> points = pointsNearSurface(mesh, 1000, 10, 21);
  const AxisAlignedBox box = mesh.bounds();
  std::mt19937 rng(22);
  std::uniform_real_distribution<float> unit(0, 1);
  const Vector3f lo = box.min - Vector3f::Constant(200);
  const Vector3f size = box.extent() + Vector3f::Constant(400);
  while (points.size() < 2000) points.push_back(lo + Vector3f{unit(rng), unit(rng), unit(rng)}.cwiseProduct(size));

  for (const Vector3f& p : points) {
    float best = std::numeric_limits<float>::infinity();
    for (const auto& t : mesh.triangles) {
      const Vector3f q = closestPointOnTriangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
      best = std::min(best, (q - p).squaredNorm());
    }
    best = std::sqrt(best);
    const auto c = query_->closest(p);
    ASSERT_LT(c.triangle, mesh.triangles.size());
    // Ties between triangles sharing an edge may round differently in the last bits.
    EXPECT_NEAR(c.distance, best, 1e-4f + 1e-6f * best) << "at " << p.transpose();
    // The reported point is that triangle's closest point, at the reported distance.
    const auto& t = mesh.triangles[c.triangle];
    expectNear(closestPointOnTriangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]), c.point, 0);
    EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-5f * std::max(1.f, c.distance));
    EXPECT_EQ(query_->distance(p), c.distance);
  }
}

TEST_F(BodyMeshTest, ABoundedQueryFindsTheSamePointWithinTheBoundAndNothingBeyondIt) {
  const TriangleMesh& mesh = *body_;
  const std::vector<Vector3f> points = pointsNearSurface(mesh, 2000, 60, 23);
  std::size_t found = 0, beyond = 0;
  for (const float within : {0.0f, 5.0f, 30.0f}) {
    for (const Vector3f& p : points) {
      const auto unbounded = query_->closest(p);
      const auto bounded = query_->closest(p, within);
      if (unbounded.distance < within) {
        ++found;
        // The same point at the same distance; of triangles equally near (an edge, a corner) either
        // may be named, and the one named has that point.
        ASSERT_LT(bounded.triangle, mesh.triangles.size()) << "at " << p.transpose() << " within " << within;
        EXPECT_NEAR(bounded.distance, unbounded.distance, 1e-5f * std::max(1.0f, unbounded.distance));
        expectNear(bounded.point, unbounded.point, 1e-4f);
        const auto& t = mesh.triangles[bounded.triangle];
        expectNear(closestPointOnTriangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]), bounded.point, 1e-5f);
      } else {
        ++beyond;
        EXPECT_EQ(bounded.triangle, ClosestPoint::kNoTriangle) << "at " << p.transpose() << " within " << within;
        EXPECT_EQ(bounded.distance, std::numeric_limits<float>::infinity());
      }
    }
  }
  // Both cases were exercised.
  EXPECT_GT(found, 500u);
  EXPECT_GT(beyond, 500u);
  EXPECT_EQ(query_->closest(points[0], -1).triangle, ClosestPoint::kNoTriangle);
  EXPECT_TRUE(std::isnan(query_->closest(points[0], std::numeric_limits<float>::quiet_NaN()).distance));
}

TEST_F(BodyMeshTest, TwoThreadsGiveIdenticalResults) {
  const std::vector<Vector3f> points = pointsNearSurface(*body_, 20000, 10, 31);
  std::vector<ClosestPoint> reference;
  reference.reserve(points.size());
  for (const auto& p : points) reference.push_back(query_->closest(p));

  std::array<std::vector<ClosestPoint>, 2> results;
  {
    std::array<std::jthread, 2> threads;
    for (std::size_t k = 0; k < threads.size(); ++k) {
      threads[k] = std::jthread([&, k] {
        results[k].reserve(points.size());
        // One thread walks forwards, the other backwards, so that they meet in the middle.
        for (std::size_t i = 0; i < points.size(); ++i) {
          const std::size_t index = (k == 0) ? i : points.size() - 1 - i;
          results[k].push_back(query_->closest(points[index]));
        }
        if (k == 1) std::reverse(results[k].begin(), results[k].end());
      });
    }
  }
  for (const auto& result : results) {
    ASSERT_EQ(result.size(), points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      ASSERT_EQ(result[i].triangle, reference[i].triangle) << "point " << i;
      ASSERT_EQ(result[i].distance, reference[i].distance) << "point " << i;
      ASSERT_EQ(result[i].point, reference[i].point) << "point " << i;
    }
  }
}

// Not an assertion: prints the query rate for points within 10 mm of the body.
TEST_F(BodyMeshTest, QueryRateNearTheSurface) {
  const std::size_t count = kSanitized ? 100000 : 1000000;
  const std::vector<Vector3f> points = pointsNearSurface(*body_, count, 10, 41);
  for (unsigned threadCount : {1u, 2u}) {
    std::vector<double> sums(threadCount, 0);
    const auto start = std::chrono::steady_clock::now();
    {
      std::vector<std::jthread> threads;
      for (unsigned k = 0; k < threadCount; ++k) {
        threads.emplace_back([&, k] {
          double sum = 0;
          for (std::size_t i = k; i < points.size(); i += threadCount) sum += query_->distance(points[i]);
          sums[k] = sum;
        });
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double meanDistance = std::accumulate(sums.begin(), sums.end(), 0.0) / double(count);
    std::printf(
        "[          ] %zu queries within 10 mm of the body (%zu triangles), %u thread%s: %.3f s, %.2f M/s "
        "(mean distance %.3f mm)%s\n",
        count, body_->triangles.size(), threadCount, threadCount == 1 ? "" : "s", seconds,
        double(count) / seconds / 1e6, meanDistance, kSanitized ? " [sanitized build]" : "");
    EXPECT_GT(meanDistance, 0);
    EXPECT_LT(meanDistance, 10);
  }
}

TEST(MeshDistanceQuery, RejectsEmptyAndInvalidMeshes) {
  const auto empty = MeshDistanceQuery::create(TriangleMesh{});
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(empty.error().message.find("no triangles"), std::string::npos) << empty.error().message;

  TriangleMesh pointsOnly;
  pointsOnly.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_FALSE(MeshDistanceQuery::create(pointsOnly));

  TriangleMesh badIndex = pointsOnly;
  badIndex.triangles = {{0, 1, 2}, {0, 1, 3}};
  const auto bad = MeshDistanceQuery::create(badIndex);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(bad.error().message.find("triangle 1"), std::string::npos) << bad.error().message;

  TriangleMesh notFinite = pointsOnly;
  notFinite.triangles = {{0, 1, 2}};
  notFinite.vertices[2].y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(MeshDistanceQuery::create(notFinite));

  TriangleMesh huge = pointsOnly;
  huge.triangles = {{0, 1, 2}};
  huge.vertices[1].x() = 1e20f;
  EXPECT_FALSE(MeshDistanceQuery::create(huge));
}

TEST(MeshDistanceQuery, MeshOfOnlyDegenerateTrianglesIsMeasured) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {2, 0, 0}, {1, 0, 0}, {5, 5, 5}};
  mesh.triangles = {{0, 1, 2}, {3, 3, 3}};  // a collinear one and a point
  auto query = MeshDistanceQuery::create(mesh);
  ASSERT_TRUE(query) << query.error().message;
  const auto c = query->closest({1.5f, 0.6f, 0.8f});
  EXPECT_EQ(c.triangle, 0u);
  expectNear(c.point, {1.5f, 0, 0}, 1e-6f);
  EXPECT_FLOAT_EQ(c.distance, 1);
  const auto d = query->closest({5, 5, 6});
  EXPECT_EQ(d.triangle, 1u);
  EXPECT_FLOAT_EQ(d.distance, 1);
}

TEST(MeshDistanceQuery, NonFiniteQueryGivesNaN) {
  auto query = MeshDistanceQuery::create(unitCube());
  ASSERT_TRUE(query);
  const auto c = query->closest({std::numeric_limits<float>::quiet_NaN(), 0, 0});
  EXPECT_TRUE(std::isnan(c.distance));
  EXPECT_EQ(c.triangle, ClosestPoint::kNoTriangle);
  EXPECT_TRUE(std::isnan(query->distance({std::numeric_limits<float>::infinity(), 0, 0})));
}

TEST(MeshDistanceQuery, MovesKeepTheSolver) {
  auto created = MeshDistanceQuery::create(unitCube());
  ASSERT_TRUE(created);
  MeshDistanceQuery moved(std::move(*created));
  EXPECT_FLOAT_EQ(moved.distance({0.5f, 0.5f, 3}), 2);
  auto other = MeshDistanceQuery::create(cubeSphere(10, 4));
  ASSERT_TRUE(other);
  moved = std::move(*other);
  EXPECT_NEAR(moved.distance({0, 0, 0}), 10, 1.5f);
}

}  // namespace
}  // namespace scanstation
