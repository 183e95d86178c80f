// The semantic body end to end on scans of known truth: a shipped body synthesised at the default
// noise, processed into a cloud, then built into a semantic body, and its girths compared with
// the tape girths of the source mesh cut by the very same planes.
//
// Two rigs: the quarter-resolution test rig (4 mm pixel pitch, fast) and the half-resolution one
// (2 mm, about the station's point spacing after fusion). What holds, and is asserted:
// - the pipeline segments the bodies, also under a dark band at the hips, and the woven surface
//   is one closed, oriented 2-manifold;
// - chest, waist, hip and thighs within ISO 20685-1's 9 mm, and the ankles within its 4 mm, on
//   both rigs; on the half rig also the neck and upper arms within 4 mm;
// - the inseam agrees with the source's;
// - stature within 4 mm where the hair is not dark;
// - under the band the hip is flagged as bridged.
// What does not yet (issue 4): the wrists (hands are partly unseen and the wrist's section is
// cut short), the neck and upper arms on the quarter rig, the hip and crotch under the band,
// stature under dark hair (its top 110 mm is unseen: the dome's guess is 20-45 mm low), and a
// surface free of self-intersections (it is one closed oriented 2-manifold, asserted, but folds
// a few triangles where hands and the crotch branch). Every girth's error is printed, so a
// change that improves them shows.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <ostream>

#include "scan_fixtures.hpp"
#include "scanstation/body/semantic_body.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/mesh/mesh_topology.hpp"
#include "scanstation/mesh/self_intersection.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation::body {
namespace {

const std::filesystem::path kSource = SCANSTATION_SOURCE_DIR;

struct ScannedBody {
  TriangleMesh source;
  SemanticBody body;
};

struct ScanCase {
  std::string body;
  std::string rig;
  bool darkBand = false;  // dark underwear at the hips: no data from 0.46 H to 0.54 H round the torso
  bool darkHair = true;   // the top 110 mm of the head
};
void PrintTo(const ScanCase& scan, std::ostream* out) {
  *out << scan.body << " on " << scan.rig << (scan.darkBand ? " with the dark band" : "") << (scan.darkHair ? "" : " with fair hair");
}

ScannedBody scanAndBuild(const ScanCase& scan) {
  ScannedBody out;
  const std::string& name = scan.body;
  out.source = readObj(kSource / "tests/data/bodies" / name / "body.obj").value();
  const RigDefinition rig = loadRigToml(kSource / "config/rigs" / (scan.rig + ".toml")).value();
  auto scene = SynthScene::create(out.source, 700).value();
  SynthOptions options;
  options.darkBand = scan.darkBand;
  if (!scan.darkHair) options.hairAlbedo = options.skinAlbedo;
  auto captures = test::synthesiseCaptures(rig, scene, options).value();
  ScanProcessor processor(rig);
  const PointCloud cloud = processor.process(captures).value().cloud;
  auto sections = cloudSections(cloud).value();
  auto built = buildSemanticBody(*sections, {});
  EXPECT_TRUE(built.has_value()) << name << ": " << built.error().message;
  if (built) out.body = std::move(*built);
  return out;
}

class BodyFromScan : public testing::TestWithParam<ScanCase> {};

TEST_P(BodyFromScan, TorsoGirthsMatchTheSourceWithinIso20685AndTheSurfaceIsClosed) {
  const ScannedBody scanned = scanAndBuild(GetParam());
  ASSERT_FALSE(scanned.body.measurements.girths.empty());
  auto truth = meshSections(scanned.source).value();
  for (const Girth& g : scanned.body.measurements.girths) {
    if (GetParam().darkBand && g.name == "hip") {
      // Inside the band nothing was measured: the hip section is filled, and says so.
      EXPECT_GT(g.bridged, 0.5f) << "the hip under the dark band is flagged as bridged";
      continue;
    }
    const bool horizontal = g.normal.y() > 0.999f;
    const PlaneGirth source = girthInPlane(*truth, SectionPlane::through(g.point, g.normal), horizontal ? 1e9f : 160);
    ASSERT_TRUE(source.found) << g.name << ": the plane's point is not inside the source's section";
    const float error = g.value - source.tape;
    std::printf("%s on %s: %-16s ours %7.1f  source %7.1f  error %+6.1f mm  bridged %.2f\n", GetParam().body.c_str(),
                GetParam().rig.c_str(), g.name.c_str(), g.value, source.tape, error, g.bridged);
    const bool halfRig = GetParam().rig == "tc2-12-half";
    const bool large = g.name == "chest" || g.name == "waist" || g.name == "hip" || g.name.ends_with("_thigh");
    const bool small = g.name.ends_with("_ankle") || (halfRig && (g.name == "neck" || g.name.ends_with("_upper_arm")));
    if (large) {
      EXPECT_LE(std::abs(error), 9.0f) << g.name;
    }
    if (small) {
      EXPECT_LE(std::abs(error), 4.0f) << g.name;
    }
  }
  const MeshTopologyReport topology = analyseTopology(scanned.body.surface.mesh);
  EXPECT_TRUE(topology.closedOrientedManifold()) << topology.describe();
  EXPECT_EQ(topology.components, 1u) << topology.describe();
  // Not yet free of self-intersections (a few folds where hands and the crotch branch; see the
  // note at the top): counted, so a change that removes them shows.
  std::printf("%s on %s: surface %s, %zu self-intersections\n", GetParam().body.c_str(), GetParam().rig.c_str(),
              topology.describe().c_str(), findSelfIntersections(scanned.body.surface.mesh, 10000).size());
  // The inseam is read off the legs' merge, which the unseen inner thighs do not move much.
  auto fromMesh = buildSemanticBody(*truth, {}).value();
  std::printf("%s on %s: stature ours %.1f source %.1f\n", GetParam().body.c_str(), GetParam().rig.c_str(),
              scanned.body.measurements.stature, fromMesh.measurements.stature);
  const float inseam = scanned.body.measurements.length("inseam")->value, truthInseam = fromMesh.measurements.length("inseam")->value;
  std::printf("%s on %s: inseam ours %.1f source %.1f\n", GetParam().body.c_str(), GetParam().rig.c_str(), inseam, truthInseam);
  if (!GetParam().darkBand) {  // under the band the crotch is a guess (see the note at the top)
    EXPECT_NEAR(inseam, truthInseam, 15.0f);
  }
  if (!GetParam().darkHair) {
    EXPECT_NEAR(scanned.body.measurements.stature, fromMesh.measurements.stature, 4.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedBodies, BodyFromScan,
                         testing::Values(ScanCase{"mh_male_average", "tc2-12-test"}, ScanCase{"mh_female_average", "tc2-12-test"},
                                         ScanCase{"mh_male_average", "tc2-12-test", true},
                                         ScanCase{"mh_male_average", "tc2-12-half"}, ScanCase{"mh_female_average", "tc2-12-half"},
                                         ScanCase{"mh_male_heavy_older", "tc2-12-half"}, ScanCase{"mh_female_average", "tc2-12-half", true},
                                         ScanCase{"mh_male_average", "tc2-12-half", false, false}),
                         [](const testing::TestParamInfo<ScanCase>& param) {
                           return param.param.body + "_" + (param.param.rig == "tc2-12-half" ? "half" : "quarter") +
                                  (param.param.darkBand ? "_dark_band" : "") + (param.param.darkHair ? "" : "_fair_hair");
                         });

}  // namespace
}  // namespace scanstation::body
