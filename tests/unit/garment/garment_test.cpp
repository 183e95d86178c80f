// The garment library fitted on the semantic bodies of tests/data (built from their meshes):
// every garment an edge-manifold surface whose only boundaries are its openings, each opening at
// its edge's height; nothing of it inside the body, and nothing of the body through it; a
// T-shirt's chest girth the body's plus 2 pi times the ease; a length stroke moves its edge to
// its height; smoothing keeps the girth; a T-shirt worn over trousers stays outside them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "fitting_bodies.hpp"
#include "mesh_openings.hpp"
#include "scanstation/garment/fit.hpp"
#include "scanstation/garment/length_stroke.hpp"
#include "scanstation/mesh/mesh_smoothing.hpp"
#include "scanstation/mesh/mesh_topology.hpp"

namespace scanstation::garment {
namespace {

using test::FittingBody;
using test::fittingBody;
using test::boundaryLoops;

const GarmentSpec& spec(const std::string& name) { return *findGarment(name).value(); }

std::vector<float> edgeHeights(const GarmentSpec& g, const Parameters& p) {
  if (g.kind == GarmentKind::TShirt || g.kind == GarmentKind::LongSleevedTop) return {p.at("hem"), p.at("sleeve"), p.at("sleeve"), p.at("neckline")};
  return {p.at("leg_hem"), p.at("leg_hem"), p.at("waist")};
}

// The tape girth of the garment's section through the body's chest girth's point.
float garmentGirthAt(const TriangleMesh& garment, const body::Girth& at) {
  const body::SectionPlane plane = body::SectionPlane::through(at.point, at.normal);
  for (const body::Contour& c : body::meshSections(garment).value()->section(plane))
    if (body::contains(c.points, plane.project(at.point))) return body::tapeLength(c.points);
  return 0;
}

struct Case {
  std::string body, garment;
};
void PrintTo(const Case& c, std::ostream* out) { *out << c.garment << " on " << c.body; }

class FittedGarmentOnBody : public testing::TestWithParam<Case> {};

TEST_P(FittedGarmentOnBody, IsEdgeManifoldWithItsOpeningsAsItsOnlyBoundaryAtTheirHeights) {
  FittingBody& b = fittingBody(GetParam().body);
  const GarmentSpec& g = spec(GetParam().garment);
  const Parameters p = resolveParameters(g, b.levels, {}).value();
  const FittedGarment fitted = fitGarment(*b.form, g, p).value();
  const MeshTopologyReport report = analyseTopology(fitted.garment.mesh);
  EXPECT_EQ(report.nonManifoldEdges, 0u) << report.describe();
  EXPECT_EQ(report.inconsistentEdges, 0u) << report.describe();
  EXPECT_EQ(report.degenerateFaces, 0u) << report.describe();
  EXPECT_EQ(report.components, 1u) << report.describe();
  EXPECT_EQ(fitted.garment.faceParts.size(), fitted.garment.mesh.triangles.size());
  // One boundary loop per opening, each level at its edge's height (Loop subdivision and the
  // penetration response keep edges where they are).
  std::vector<float> expected = edgeHeights(g, p);
  const auto loops = boundaryLoops(fitted.garment.mesh);
  ASSERT_EQ(loops.size(), expected.size());
  for (const auto& loop : loops) {
    const float y = fitted.garment.mesh.vertices[loop.front()].y();
    for (std::uint32_t v : loop) EXPECT_NEAR(fitted.garment.mesh.vertices[v].y(), y, 0.01f);
    const auto match = std::ranges::find_if(expected, [&](float e) { return std::abs(e - y) < 0.01f; });
    ASSERT_NE(match, expected.end()) << "an opening at " << y << " mm is at no edge's height";
    expected.erase(match);
  }
}

TEST_P(FittedGarmentOnBody, NothingOfItIsInsideTheBodyAndNothingOfTheBodyPokesThrough) {
  FittingBody& b = fittingBody(GetParam().body);
  const GarmentSpec& g = spec(GetParam().garment);
  const Parameters p = resolveParameters(g, b.levels, {}).value();
  const FitOptions options;
  const FittedGarment fitted = fitGarment(*b.form, g, p, nullptr, options).value();
  const TriangleMesh& mesh = fitted.garment.mesh;
  const std::vector<std::uint8_t> inBody = insideVolume(b.body.surface.mesh, mesh.vertices);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    ASSERT_FALSE(inBody[v]) << "garment vertex " << v << " is inside the body";
    ASSERT_GE(b.form->distance().distance(mesh.vertices[v]), options.sigmaMm - 0.05f) << "garment vertex " << v;
  }
  const std::vector<std::uint8_t> covered = coveredVertices(*b.form, g, p);
  const std::vector<std::uint8_t> inGarment = insideVolume(mesh, b.body.surface.mesh.vertices);
  std::size_t through = 0;
  for (std::size_t v = 0; v < covered.size(); ++v) through += covered[v] && !inGarment[v];
  EXPECT_EQ(through, 0u) << "body vertices outside the garment that covers them";
}

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (const char* body : {"mh_male_average", "mh_female_average", "mh_male_heavy_older", "scan:mh_female_average"})
    for (const GarmentSpec& g : garmentLibrary()) cases.push_back({body, g.name});
  return cases;
}
INSTANTIATE_TEST_SUITE_P(Library, FittedGarmentOnBody, testing::ValuesIn(allCases()),
                         [](const testing::TestParamInfo<Case>& param) {
                           std::string body = param.param.body;
                           if (body.starts_with("scan:")) body = "scanned_" + body.substr(5);
                           return param.param.garment + "_on_" + body;
                         });

class TShirtEase : public testing::TestWithParam<float> {};

TEST_P(TShirtEase, ChestGirthIsTheBodysPlusTwoPiTimesTheEase) {
  FittingBody& b = fittingBody("mh_male_average");
  const float ease = GetParam();
  const Parameters p = resolveParameters(spec("t_shirt"), b.levels, {{"ease", ease}}).value();
  const FittedGarment fitted = fitGarment(*b.form, spec("t_shirt"), p).value();
  const body::Girth& chest = *b.body.measurements.girth("chest");
  const float expected = chest.value + 2 * std::numbers::pi_v<float> * ease;
  EXPECT_NEAR(garmentGirthAt(fitted.garment.mesh, chest), expected, 0.01f * expected);
}
INSTANTIATE_TEST_SUITE_P(Eases, TShirtEase, testing::Values(5.0f, 20.0f, 45.0f));

// HC smoothing (with the ring at the bust, which the top hangs from, held) keeps the girths of
// the garment elsewhere too: at the waist, where nothing is held.
TEST(Smoothing, KeepsTheTShirtsGirths) {
  FittingBody& b = fittingBody("mh_female_average");
  const Parameters p = resolveParameters(spec("t_shirt"), b.levels, {}).value();
  Garment pattern = makePattern(*b.form, spec("t_shirt"), p).value();
  const body::Girth& chest = *b.body.measurements.girth("chest");
  const body::Girth& waist = *b.body.measurements.girth("waist");
  const float chestBefore = garmentGirthAt(pattern.mesh, chest), waistBefore = garmentGirthAt(pattern.mesh, waist);
  ASSERT_GT(waistBefore, 0);
  SmoothingOptions smoothing;
  smoothing.fixed.assign(pattern.hanging.begin(), pattern.hanging.end());
  ASSERT_TRUE(smoothMesh(pattern.mesh, smoothing));
  EXPECT_NEAR(garmentGirthAt(pattern.mesh, chest), chestBefore, 0.005f * chestBefore);
  EXPECT_NEAR(garmentGirthAt(pattern.mesh, waist), waistBefore, 0.005f * waistBefore);
}

TEST(LengthStroke, PutsTheEdgeAtItsHeight) {
  FittingBody& b = fittingBody("mh_male_average");
  // A slightly wavy, unevenly sampled level stroke across the hips.
  const std::vector<body::Point2> stroke{{-180, 901}, {-120, 904}, {-20, 898}, {60, 903}, {190, 899}};
  const std::vector<body::BodyPart> trunk{body::BodyPart::Torso};
  const float height = strokeHeight(stroke, *b.form, trunk).value();
  const Parameters p = resolveParameters(spec("t_shirt"), b.levels, {{"hem", height}}).value();
  const FittedGarment fitted = fitGarment(*b.form, spec("t_shirt"), p).value();
  float lowest = 1e9f;
  for (const Eigen::Vector3f& v : fitted.garment.mesh.vertices) lowest = std::min(lowest, v.y());
  EXPECT_NEAR(lowest, 901.0f, 2.0f);
}

TEST(LengthStroke, BesideTheBodyOrNotLevelIsRefused) {
  FittingBody& b = fittingBody("mh_male_average");
  const std::vector<body::BodyPart> trunk{body::BodyPart::Torso};
  auto beside = strokeHeight({{700, 900}, {800, 902}}, *b.form, trunk);
  ASSERT_FALSE(beside);
  EXPECT_NE(beside.error().message.find("misses the body's torso"), std::string::npos) << beside.error().message;
  // Across a hand hanging at the hips, not the torso: a hem is not set there.
  const float hand = b.body.measurements.landmark("left_wrist")->position.x();
  EXPECT_FALSE(strokeHeight({{hand - 20, 900}, {hand + 40, 902}}, *b.form, trunk));
  auto steep = strokeHeight({{-100, 800}, {100, 1000}}, *b.form, trunk);
  ASSERT_FALSE(steep);
  EXPECT_NE(steep.error().message.find("not level"), std::string::npos) << steep.error().message;
  EXPECT_FALSE(strokeHeight({{0, 900}}, *b.form, trunk));
  EXPECT_FALSE(strokeHeight({{0, 900}, {std::nanf(""), 900}}, *b.form, trunk));
}

TEST(Layers, TShirtOverTrousersStaysOutsideThem) {
  FittingBody& b = fittingBody("mh_male_average");
  const Parameters trouserParameters = resolveParameters(spec("tight_trousers"), b.levels, {}).value();
  const FittedGarment trousers = fitGarment(*b.form, spec("tight_trousers"), trouserParameters).value();
  // The hem well over the waistband.
  const Parameters shirt = resolveParameters(spec("t_shirt"), b.levels, {{"hem", b.levels.waist - 60}}).value();
  const FitOptions options;
  const FittedGarment over = fitGarment(*b.form, spec("t_shirt"), shirt, &trousers.garment, options).value();
  ASSERT_TRUE(over.under.has_value());
  const std::vector<std::uint8_t> inTrousers = insideVolume(trousers.garment.mesh, over.garment.mesh.vertices);
  const auto trousersDistance = MeshDistanceQuery::create(trousers.garment.mesh).value();
  const float top = trousers.garment.mesh.bounds().max.y();
  for (std::size_t v = 0; v < over.garment.mesh.vertices.size(); ++v) {
    const Eigen::Vector3f& q = over.garment.mesh.vertices[v];
    if (q.y() > top - 1) continue;
    ASSERT_FALSE(inTrousers[v]) << "shirt vertex " << v << " at " << q.transpose() << " is inside the trousers";
    ASSERT_GE(trousersDistance.distance(q), options.sigmaMm - 0.05f) << "shirt vertex " << v;
  }
}

// The form keeps the sections it cut: a section asked for again, or after the form has kept so
// many that it started again, is the section a new form cuts.
TEST(DressForm, ASectionAskedForAgainIsTheOneCutTheFirstTime) {
  const FittingBody& b = fittingBody("mh_female_average");
  const DressForm fresh = DressForm::create(b.body.surface, b.levels).value();
  const auto same = [](const std::vector<PartContour>& x, const std::vector<PartContour>& y) {
    return x.size() == y.size() && std::ranges::equal(x, y, [](const PartContour& a, const PartContour& c) {
             return a.part == c.part && a.contour.points == c.contour.points;
           });
  };
  const float low = b.levels.ankle, high = b.levels.neck;
  for (int pass = 0; pass < 2; ++pass)
    for (int i = 0; i < 700; i += pass ? 50 : 1) {
      const float y = low + (high - low) * float(i) / 700;
      const std::vector<PartContour> kept = b.form->sectionAt(y);
      ASSERT_FALSE(kept.empty()) << "at " << y;
      if (i % 50 == 0) {
        EXPECT_TRUE(same(kept, fresh.sectionAt(y))) << "at " << y << ", pass " << pass;
      }
    }
}

TEST(Library, HasFiveGarmentsWhoseDefaultsAreInTheirRanges) {
  FittingBody& b = fittingBody("mh_female_average");
  EXPECT_GE(garmentLibrary().size(), 5u);
  for (const GarmentSpec& g : garmentLibrary())
    for (const ParameterSpec& p : garmentParameters(g, b.levels)) {
      EXPECT_LE(p.min, p.value) << g.name << " " << p.name;
      EXPECT_LE(p.value, p.max) << g.name << " " << p.name;
      EXPECT_FALSE(p.description.empty());
    }
}

TEST(Library, UnknownOrOutOfRangeParametersAreRefusedByName) {
  FittingBody& b = fittingBody("mh_female_average");
  auto unknown = resolveParameters(spec("shorts"), b.levels, {{"sleeve", 1000}});
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("no parameter 'sleeve'"), std::string::npos) << unknown.error().message;
  auto high = resolveParameters(spec("t_shirt"), b.levels, {{"hem", 1700}});
  ASSERT_FALSE(high);
  EXPECT_NE(high.error().message.find("hem"), std::string::npos);
  EXPECT_NE(high.error().message.find("out of range"), std::string::npos);
  EXPECT_FALSE(resolveParameters(spec("t_shirt"), b.levels, {{"density", 1.5f}}));
  EXPECT_FALSE(resolveParameters(spec("t_shirt"), b.levels, {{"ease", std::nanf("")}}));
  auto missing = findGarment("cape");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("t_shirt"), std::string::npos) << "names the garments there are";
}

}  // namespace
}  // namespace scanstation::garment
