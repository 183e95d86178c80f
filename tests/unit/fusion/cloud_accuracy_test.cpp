// The cloud against the truth it was synthesised from, at the station's resolution: the
// default rig's cameras, with the heads of two schedule groups (front-low + back-high,
// front-mid + back-mid) so that a scan renders in a couple of seconds.
// Targets (issue 3): RMS <= 0.3 mm without noise and <= 1.0 mm at the default noise; under
// 0.1 % of points beyond 5 mm; 95 % of the usable surface within 3 mm of a point.

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>

#include "scan_fixtures.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = SCANSTATION_SOURCE_DIR;

TriangleMesh standingCylinder(float radius, float height, int segments) {
  TriangleMesh mesh;
  for (float y : {0.f, height})
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * std::numbers::pi * i / segments;
      mesh.vertices.emplace_back(radius * float(std::cos(a)), y, radius * float(std::sin(a)));
    }
  mesh.vertices.emplace_back(0.f, 0.f, 0.f);
  mesh.vertices.emplace_back(0.f, height, 0.f);
  const auto n = std::uint32_t(segments), bottom = 2 * n, top = 2 * n + 1;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    mesh.triangles.push_back({i, n + j, j});
    mesh.triangles.push_back({i, n + i, n + j});
    mesh.triangles.push_back({bottom, i, j});
    mesh.triangles.push_back({top, n + j, n + i});
  }
  return mesh;
}

struct Subject {
  std::string name;
  TriangleMesh mesh;
};

struct ScanOfTruth {
  ProcessedScan scan;
  test::CloudAccuracy accuracy;
  test::SurfaceCoverage coverage;
};

class CloudAccuracy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const RigDefinition full = loadRigToml(kSource / "config/rigs/tc2-12.toml").value();
    rig_ = std::make_unique<RigDefinition>(test::rigWithGroups(full, {0, 4}));
    processor_ = std::make_unique<ScanProcessor>(*rig_);
  }
  static void TearDownTestSuite() {
    processor_.reset();
    rig_.reset();
  }

  static ScanOfTruth scan(const TriangleMesh& mesh, double noise, const std::set<std::string>& dropped = {}) {
    auto scene = SynthScene::create(mesh, 700).value();
    SynthOptions options;
    options.readNoise = noise;
    options.droppedHeads = dropped;
    auto captures = test::synthesiseCaptures(*rig_, scene, options).value();
    auto scan = processor_->process(captures);
    EXPECT_TRUE(scan) << scan.error().message;
    ScanOfTruth out{std::move(*scan), {}, {}};
    const auto truth = MeshDistanceQuery::create(mesh).value();
    out.accuracy = test::measureAccuracy(out.scan.cloud, truth);
    RigDefinition seeing = *rig_;
    std::erase_if(seeing.heads, [&](const Head& h) { return dropped.contains(h.id); });
    out.coverage = test::measureCoverage(out.scan.cloud, mesh, scene, seeing, options, 3, 20000);
    return out;
  }

  static Subject body(const std::string& name) {
    return {name, readObj(kSource / "tests/data/bodies" / name / "body.obj").value()};
  }

  static std::unique_ptr<RigDefinition> rig_;
  static std::unique_ptr<ScanProcessor> processor_;
};

std::unique_ptr<RigDefinition> CloudAccuracy::rig_;
std::unique_ptr<ScanProcessor> CloudAccuracy::processor_;

void expectWithin(const ScanOfTruth& s, double rmsLimit, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_GT(s.accuracy.points, 10000u);
  EXPECT_LE(s.accuracy.rmsMm, rmsLimit);
  EXPECT_LT(s.accuracy.fractionBeyond5Mm, 0.001);
  EXPECT_GT(s.coverage.visibleSamples, 1000u);
  EXPECT_GE(s.coverage.coveredFraction, 0.95);
  std::printf("%s: %zu points, RMS %.3f mm, beyond 5 mm %.4f %%, max %.1f mm, usable surface covered %.1f %%\n", what.c_str(),
              s.accuracy.points, s.accuracy.rmsMm, 100 * s.accuracy.fractionBeyond5Mm, s.accuracy.maxMm,
              100 * s.coverage.coveredFraction);
}

TEST_F(CloudAccuracy, CylinderWithoutNoise) { expectWithin(scan(standingCylinder(150, 1800, 720), 0), 0.3, "cylinder, no noise"); }

TEST_F(CloudAccuracy, CylinderAtDefaultNoise) {
  expectWithin(scan(standingCylinder(150, 1800, 720), SynthOptions{}.readNoise), 1.0, "cylinder, default noise");
}

TEST_F(CloudAccuracy, BodyWithoutNoise) { expectWithin(scan(body("mh_male_average").mesh, 0), 0.3, "mh_male_average, no noise"); }

TEST_F(CloudAccuracy, EveryShippedBodyAtDefaultNoise) {
  for (const char* name : {"mh_male_average", "mh_female_average", "mh_male_heavy_older"})
    expectWithin(scan(body(name).mesh, SynthOptions{}.readNoise), 1.0, std::string(name) + ", default noise");
}

TEST_F(CloudAccuracy, ADroppedHeadDegradesTheScanAndIsNamed) {
  const auto s = scan(body("mh_female_average").mesh, SynthOptions{}.readNoise, {"front-mid"});
  expectWithin(s, 1.0, "mh_female_average without front-mid");
  const auto& heads = s.scan.report.heads;
  const auto it = std::ranges::find(heads, "front-mid", &HeadScanReport::headId);
  ASSERT_NE(it, heads.end());
  EXPECT_EQ(it->status, "missing");
  EXPECT_NE(scanReportToJson(s.scan.report).find("\"heads_missing\": [\n  \"front-mid\""), std::string::npos)
      << scanReportToJson(s.scan.report);
  // The report can tell, from the cloud alone, that less of the body was seen.
  const auto full = scan(body("mh_female_average").mesh, SynthOptions{}.readNoise);
  EXPECT_LT(s.scan.report.surfaceSeen, full.scan.report.surfaceSeen - 0.02)
      << s.scan.report.surfaceSeen << " vs " << full.scan.report.surfaceSeen;
}

TEST_F(CloudAccuracy, AHeadThatSawNothingIsReportedBlindAndTheScanGoesOn) {
  const TriangleMesh mesh = body("mh_male_average").mesh;
  auto scene = SynthScene::create(mesh, 700).value();
  auto captures = test::synthesiseCaptures(*rig_, scene, SynthOptions{}).value();
  // front-mid's frames all dark: a lens cap, a dead projector.
  auto& blind = *std::ranges::find(captures, "front-mid", &HeadCapture::headId);
  for (auto& frame : blind.frames) std::ranges::fill(frame.pixels, std::uint8_t(3));
  auto scan = processor_->process(captures);
  ASSERT_TRUE(scan) << scan.error().message;
  const auto& heads = scan->report.heads;
  EXPECT_EQ(std::ranges::find(heads, "front-mid", &HeadScanReport::headId)->status, "blind");
  EXPECT_EQ(std::ranges::find(heads, "back-mid", &HeadScanReport::headId)->status, "ok");
  EXPECT_GT(scan->cloud.points.size(), 50000u);
  EXPECT_NE(scanReportToJson(scan->report).find("\"heads_degraded\": [\n  \"front-mid\""), std::string::npos);
}

TEST_F(CloudAccuracy, AnEmptyBoothIsAClearFailure) {
  // Nothing but a speck on the platform: the heads see only the floor.
  TriangleMesh speck;
  speck.vertices = {{0, 1, 0}, {1, 1, 0}, {0, 1, 1}};
  speck.triangles = {{0, 1, 2}};
  auto scene = SynthScene::create(speck, 700).value();
  auto captures = test::synthesiseCaptures(*rig_, scene, SynthOptions{}).value();
  auto result = processor_->process(captures);
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("no body in the booth"), std::string::npos) << result.error().message;
}

TEST_F(CloudAccuracy, FusionHasLessNoiseThanAnyHeadAlone) {
  const TriangleMesh cylinder = standingCylinder(150, 1800, 720);
  const auto truth = MeshDistanceQuery::create(cylinder).value();
  const auto fused = scan(cylinder, SynthOptions{}.readNoise);
  // The same scan with the fusion voxel so small that nothing merges: each point is one head's.
  ProcessingOptions unmerged;
  unmerged.fusion.voxelMm = 0.01f;
  auto scene = SynthScene::create(cylinder, 700).value();
  auto captures = test::synthesiseCaptures(*rig_, scene, SynthOptions{}).value();
  const auto single = ScanProcessor(*rig_, unmerged).process(captures).value();
  const auto alone = test::measureAccuracy(single.cloud, truth);
  std::printf("fused: median %.3f mm, RMS %.3f mm; heads alone: median %.3f mm, RMS %.3f mm\n", fused.accuracy.medianMm,
              fused.accuracy.rmsMm, alone.medianMm, alone.rmsMm);
  EXPECT_LT(fused.accuracy.medianMm, 0.8 * alone.medianMm);
  EXPECT_LT(fused.accuracy.rmsMm, alone.rmsMm);
  EXPECT_LT(fused.scan.cloud.points.size(), single.cloud.points.size() / 2);
}

}  // namespace
}  // namespace scanstation
