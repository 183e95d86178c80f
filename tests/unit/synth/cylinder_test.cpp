// The synthesiser against an analytic target: a cylinder of known radius standing on the
// platform. In the white frame a pixel must be lit exactly when its ray meets the cylinder
// at a point that a projector of its group reaches, give or take one pixel at a boundary
// (the silhouette, or the terminator where the light grazes the surface).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "scanstation/rig/rig_toml.hpp"
#include "scanstation/simulators/scan_synthesiser.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;

constexpr double kRadius = 150;
constexpr double kHeight = 1800;

TriangleMesh closedCylinder(int segments) {
  TriangleMesh mesh;
  for (double y : {0.0, kHeight}) {
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * std::numbers::pi * i / segments;
      mesh.vertices.emplace_back(float(kRadius * std::cos(a)), float(y), float(kRadius * std::sin(a)));
    }
  }
  const auto bottomCentre = std::uint32_t(mesh.vertices.size());
  mesh.vertices.emplace_back(0.f, 0.f, 0.f);
  mesh.vertices.emplace_back(0.f, float(kHeight), 0.f);
  const auto n = std::uint32_t(segments);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    mesh.triangles.push_back({i, n + j, j});
    mesh.triangles.push_back({i, n + i, n + j});
    mesh.triangles.push_back({bottomCentre, i, j});
    mesh.triangles.push_back({bottomCentre + 1, n + j, n + i});
  }
  return mesh;
}

struct AnalyticHit {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
};

// Nearest intersection of a ray with the cylinder's side or top cap.
std::optional<AnalyticHit> intersectCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  std::optional<AnalyticHit> best;
  double bestT = std::numeric_limits<double>::infinity();
  const double a = d.x() * d.x() + d.z() * d.z();
  const double b = 2 * (o.x() * d.x() + o.z() * d.z());
  const double c = o.x() * o.x() + o.z() * o.z() - kRadius * kRadius;
  const double disc = b * b - 4 * a * c;
  if (a > 0 && disc >= 0) {
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    const Eigen::Vector3d p = o + t * d;
    if (t > 0 && p.y() >= 0 && p.y() <= kHeight) {
      bestT = t;
      best = AnalyticHit{p, Eigen::Vector3d(p.x(), 0, p.z()).normalized()};
    }
  }
  if (std::abs(d.y()) > 0) {
    const double t = (kHeight - o.y()) / d.y();
    const Eigen::Vector3d p = o + t * d;
    if (t > 0 && t < bestT && p.x() * p.x() + p.z() * p.z() <= kRadius * kRadius) best = AnalyticHit{p, Eigen::Vector3d::UnitY()};
  }
  return best;
}

// 0: the ray misses; 1: it hits an unlit point; 2: it hits a lit point.
int classify(const Head& head, const std::vector<const Head*>& group, int x, int y) {
  const Eigen::Vector3d direction = head.worldFromCamera.rotation * head.camera.model.rayDirection({double(x), double(y)});
  const auto hit = intersectCylinder(head.worldFromCamera.translation, direction);
  if (!hit) return 0;
  for (const Head* other : group) {
    const Pose projector = other->worldFromProjector();
    if (hit->normal.dot(projector.translation - hit->point) <= 0) continue;  // convex: facing means unoccluded
    const auto pixel = other->projector.model.project(projector.applyInverse(hit->point));
    if (pixel && other->projector.model.contains(*pixel)) return 2;
  }
  return 1;
}

class CylinderSynthesis : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = std::make_unique<RigDefinition>(loadRigToml(fs::path(SCANSTATION_SOURCE_DIR) / "config/rigs/tc2-12-test.toml").value());
    folder_ = fs::temp_directory_path() / ("scanstation-cylinder-" + std::to_string(::getpid()));
    fs::remove_all(folder_);
    auto scene = SynthScene::create(closedCylinder(512), 700).value();
    SynthOptions options;
    options.readNoise = 0;        // exact values, so that "lit" is a sharp test
    options.platformAlbedo = 0;   // only the cylinder reflects
    options.hairDepthMm = 0;      // one albedo all over
    auto writer = RecordingWriter::create(folder_, *rig_, "cylinder_test").value();
    ASSERT_TRUE(ScanSynthesiser(scene, options).render(*rig_, writer));
    ASSERT_TRUE(writer.finish());
  }
  static void TearDownTestSuite() { fs::remove_all(folder_); }

  static std::unique_ptr<RigDefinition> rig_;
  static fs::path folder_;
};

std::unique_ptr<RigDefinition> CylinderSynthesis::rig_;
fs::path CylinderSynthesis::folder_;

TEST_F(CylinderSynthesis, WhiteFrameLightsExactlyThePixelsWhoseRaysHitALitPoint) {
  const auto recording = Recording::open(folder_).value();
  SynthOptions defaults;
  for (const Head& head : rig_->heads) {
    std::vector<const Head*> group;
    for (const auto& id : rig_->schedule[rig_->groupOf(head.id).value()]) group.push_back(rig_->findHead(id));
    const GrayImage white = recording.loadFrame(*recording.manifest().findHead(head.id), 0).value();
    const int w = white.width, h = white.height;
    // The ambient light alone gives a hit pixel this value; any projector light adds to it.
    const double scale = 255 * defaults.gain * head.camera.exposureUs / 8000.0 * defaults.skinAlbedo;
    const int ambientLevel = int(std::lround(scale * defaults.ambient));

    std::vector<int> expected(std::size_t(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) expected[std::size_t(y) * w + x] = classify(head, group, x, y);

    int lit = 0, mismatches = 0, farMismatches = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const int want = expected[std::size_t(y) * w + x];
        const int value = white.at(x, y);
        const int got = value == 0 ? 0 : value <= ambientLevel ? 1 : 2;
        lit += got == 2;
        if (got == want) continue;
        ++mismatches;
        bool nearBoundary = false;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx >= 0 && ny >= 0 && nx < w && ny < h && expected[std::size_t(ny) * w + nx] != want) nearBoundary = true;
          }
        farMismatches += !nearBoundary;
      }
    }
    EXPECT_EQ(farMismatches, 0) << head.id << ": pixels wrong by more than one pixel from a boundary";
    EXPECT_GT(lit, 1000) << head.id << ": the cylinder should fill a good part of the image";
    EXPECT_LT(mismatches, lit / 20) << head.id;
  }
}

TEST_F(CylinderSynthesis, BlackFrameShowsOnlyAmbientLight) {
  const auto recording = Recording::open(folder_).value();
  const HeadRecording& head = recording.manifest().heads.front();
  const GrayImage black = recording.loadFrame(head, 1).value();
  const GrayImage white = recording.loadFrame(head, 0).value();
  for (std::size_t i = 0; i < black.pixels.size(); ++i) ASSERT_LE(black.pixels[i], white.pixels[i]);
  EXPECT_LT(*std::ranges::max_element(black.pixels), 16);
}

}  // namespace
}  // namespace scanstation
