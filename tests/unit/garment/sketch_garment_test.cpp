// Garments from sketched outlines (thesis 6.3 to 6.7) on the bodies of tests/data (from their
// meshes, and the female from a scan of her), from sketches drawn as a hand draws them
// (tests/support/drawn_sketches): the garment's front-view silhouette
// follows the fitted sides; it is one manifold surface open only at its hem, top and sleeve ends,
// at their heights; nothing of it is inside the body; a skirt flares all round below the hips;
// moving one control point changes the garment only where that point's spline segments reach; the
// tension spans the body's hollows; strokes that make no outline are refused with what was wrong.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <ranges>

#include "drawn_sketches.hpp"
#include "fitting_bodies.hpp"
#include "mesh_openings.hpp"
#include "scanstation/garment/fit.hpp"
#include "scanstation/garment/garment_files.hpp"
#include "scanstation/garment/sketch_garment.hpp"
#include "scanstation/mesh/mesh_topology.hpp"
#include "test_recording.hpp"

namespace scanstation::garment {
namespace {

using body::BodyPart;
using body::Point2;
using test::fittingBody;

struct Case {
  std::string body;
  SketchCategory category;
};
void PrintTo(const Case& c, std::ostream* out) { *out << categoryName(c.category) << " on " << c.body; }

Sketch drawnSketch(const test::FittingBody& b, SketchCategory category, unsigned seed = 7) {
  return scanstation::test::handDrawn(category, scanstation::test::intendedOutline(category, *b.form), seed);
}

SketchOutline outlineOf(const test::FittingBody& b, SketchCategory category, unsigned seed = 7) {
  return recogniseSketch(drawnSketch(b, category, seed), *b.form).value();
}

// Where the triangles of a part cross height y, their lowest and highest x: the front view's extent.
std::optional<std::pair<float, float>> frontExtentAt(const Garment& g, BodyPart part, float y) {
  float lo = 1e30f, hi = -1e30f;
  for (std::size_t t = 0; t < g.mesh.triangles.size(); ++t) {
    if (g.faceParts[t] != part) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f &a = g.mesh.vertices[g.mesh.triangles[t][k]], &c = g.mesh.vertices[g.mesh.triangles[t][(k + 1) % 3]];
      if ((a.y() - y) * (c.y() - y) > 0 || a.y() == c.y()) continue;
      const float x = a.x() + (y - a.y()) / (c.y() - a.y()) * (c.x() - a.x());
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
  }
  if (lo > hi) return std::nullopt;
  return std::pair{lo, hi};
}

class SketchedGarmentOnBody : public testing::TestWithParam<Case> {};

TEST_P(SketchedGarmentOnBody, SilhouetteFollowsTheSketchedSides) {
  test::FittingBody& b = fittingBody(GetParam().body);
  const SketchOutline outline = outlineOf(b, GetParam().category);
  const SketchGarment coarse = makeSketchGarment(*b.form, outline).value();
  const FittedGarment fitted = fitSketch(*b.form, outline).value();
  const float bottom = coarse.hem, top = coarse.top;
  const bool sleeved = !coarse.sleeveEnds.empty();
  float sum = 0, worst = 0;
  std::size_t count = 0;
  for (const SketchCurve& c : outline.curves) {
    if (c.role != CurveRole::LowSide && c.role != CurveRole::HighSide) continue;
    const std::vector<Point2> line = c.spline.sample(2);
    const bool arm = c.segment != SketchSegment::Trunk;
    const BodyPart part = c.segment == SketchSegment::LeftArm ? BodyPart::LeftArm : c.segment == SketchSegment::RightArm ? BodyPart::RightArm : BodyPart::Torso;
    const float armpit = c.segment == SketchSegment::LeftArm ? b.levels.armpits[body::Left] : b.levels.armpits[body::Right];
    const float end = arm ? std::ranges::max(coarse.sleeveEnds) : bottom;
    const bool outer = (c.segment == SketchSegment::LeftArm && c.role == CurveRole::HighSide) || (c.segment == SketchSegment::RightArm && c.role == CurveRole::LowSide);
    // Along the part, 25 mm clear of the openings, of the curve's own ends (where the stroke
    // turned into the next) and of the armpit, where sleeve and body are sewn; an arm's outer side
    // over the shoulder, where it is the garment body's side.
    const auto [curveLow, curveHigh] = std::ranges::minmax(line | std::views::transform([](const Point2& p) { return p.y(); }));
    std::vector<std::pair<float, BodyPart>> levels;
    const float highest = std::min(arm ? armpit - 40 : sleeved ? b.levels.armpit - 40 : top - 25, curveHigh - 25);
    for (float y = std::max(end, curveLow) + 25; y <= highest; y += 10) levels.emplace_back(y, part);
    if (outer)
      for (float y = armpit + 40; y <= std::min(top, curveHigh) - 25; y += 10) levels.emplace_back(y, BodyPart::Torso);
    std::size_t measured = 0;
    for (const auto& [y, p] : levels) {
      const auto drawn = sideAt(line, c.role, y);
      const auto made = frontExtentAt(fitted.garment, p, y);
      if (!drawn || !made) continue;
      // A sleeve's inner side drawn over the garment's body (close under the arm) is where the
      // sleeve gives way to the body: it cannot be seen there.
      if (arm && !outer)
        if (const auto trunk = frontExtentAt(fitted.garment, BodyPart::Torso, y); trunk && *drawn > trunk->first - 10 && *drawn < trunk->second + 10) continue;
      const float d = std::abs((c.role == CurveRole::LowSide ? made->first : made->second) - *drawn);
      sum += d, worst = std::max(worst, d), ++count, ++measured;
      EXPECT_LT(d, 10.0f) << segmentName(c.segment) << " " << roleName(c.role) << " at y " << y;
    }
    // Every side long enough to measure is measured: a sleeve or a side missing from the garment fails.
    if (levels.size() >= 8) {
      EXPECT_GE(measured, levels.size() / 2) << segmentName(c.segment) << " " << roleName(c.role);
    }
  }
  ASSERT_GT(count, 20u);
  EXPECT_LT(sum / float(count), 3.0f) << "mean over " << count << " levels; worst " << worst;
}

TEST_P(SketchedGarmentOnBody, IsOneManifoldSurfaceOpenOnlyAtItsOpeningsAtTheirHeights) {
  test::FittingBody& b = fittingBody(GetParam().body);
  const SketchOutline outline = outlineOf(b, GetParam().category);
  const SketchGarment coarse = makeSketchGarment(*b.form, outline).value();
  const FittedGarment fitted = fitSketch(*b.form, outline).value();
  const MeshTopologyReport report = analyseTopology(fitted.garment.mesh);
  EXPECT_EQ(report.nonManifoldEdges, 0u) << report.describe();
  EXPECT_EQ(report.nonManifoldVertices, 0u) << report.describe();
  EXPECT_EQ(report.inconsistentEdges, 0u) << report.describe();
  EXPECT_EQ(report.degenerateFaces, 0u) << report.describe();
  EXPECT_EQ(report.components, 1u) << report.describe();
  // Each level opening at its height; a strapped garment's top is a neckline and two armholes.
  std::vector<float> expected{coarse.hem};
  if (coarse.straps == 0) expected.push_back(coarse.top);
  expected.insert(expected.end(), coarse.sleeveEnds.begin(), coarse.sleeveEnds.end());
  const auto loops = test::boundaryLoops(fitted.garment.mesh);
  ASSERT_EQ(loops.size(), expected.size() + (coarse.straps > 0 ? 3 : 0));
  std::size_t unlevel = 0;
  for (const auto& loop : loops) {
    const float y = fitted.garment.mesh.vertices[loop.front()].y();
    if (std::ranges::any_of(loop, [&](std::uint32_t v) { return std::abs(fitted.garment.mesh.vertices[v].y() - y) > 0.01f; })) {
      ++unlevel;
      continue;
    }
    const auto match = std::ranges::find_if(expected, [&](float e) { return std::abs(e - y) < 0.01f; });
    ASSERT_NE(match, expected.end()) << "an opening at " << y << " mm is at no edge's height";
    expected.erase(match);
  }
  EXPECT_EQ(unlevel, coarse.straps > 0 ? 3u : 0u);
}

TEST_P(SketchedGarmentOnBody, NothingOfItIsInsideTheBodyAndNothingOfTheBodyPokesThrough) {
  test::FittingBody& b = fittingBody(GetParam().body);
  const SketchOutline outline = outlineOf(b, GetParam().category);
  const FitOptions options;
  const FittedGarment fitted = fitSketch(*b.form, outline, 2, nullptr, options).value();
  const TriangleMesh& mesh = fitted.garment.mesh;
  const std::vector<std::uint8_t> inBody = insideVolume(b.body.surface.mesh, mesh.vertices);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    ASSERT_FALSE(inBody[v]) << "garment vertex " << v << " is inside the body";
    ASSERT_GE(b.form->distance().distance(mesh.vertices[v]), options.sigmaMm - 0.05f) << "garment vertex " << v << " at " << mesh.vertices[v].transpose();
  }
  const std::vector<std::uint8_t> covered = makeSketchGarment(*b.form, outline).value().covered;
  const std::vector<std::uint8_t> inGarment = insideVolume(mesh, b.body.surface.mesh.vertices);
  std::size_t through = 0;
  for (std::size_t v = 0; v < covered.size(); ++v) through += covered[v] && !inGarment[v];
  EXPECT_EQ(through, 0u) << "body vertices outside the garment that covers them";
}

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (const char* body : {"mh_female_average", "mh_male_average", "mh_male_heavy_older", "scan:mh_female_average"})
    for (SketchCategory c : {SketchCategory::Coat, SketchCategory::Skirt, SketchCategory::Dress, SketchCategory::Top}) cases.push_back({body, c});
  return cases;
}
INSTANTIATE_TEST_SUITE_P(Categories, SketchedGarmentOnBody, testing::ValuesIn(allCases()), [](const testing::TestParamInfo<Case>& param) {
  std::string body = param.param.body;
  if (body.starts_with("scan:")) body = "scanned_" + body.substr(5);
  return std::string(categoryName(param.param.category)) + "_on_" + body;
});

// The front view's extent and the depth (z) of the garment's section at height y.
std::pair<float, float> widthAndDepth(const TriangleMesh& mesh, float y) {
  float xLo = 1e30f, xHi = -1e30f, zLo = 1e30f, zHi = -1e30f;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f &a = mesh.vertices[t[k]], &c = mesh.vertices[t[(k + 1) % 3]];
      if ((a.y() - y) * (c.y() - y) > 0 || a.y() == c.y()) continue;
      const Eigen::Vector3f q = a + (y - a.y()) / (c.y() - a.y()) * (c - a);
      xLo = std::min(xLo, q.x()), xHi = std::max(xHi, q.x()), zLo = std::min(zLo, q.z()), zHi = std::max(zHi, q.z());
    }
  return {xHi - xLo, zHi - zLo};
}

TEST(SketchedSkirt, FlaresAllRoundBelowTheHipsAsDrawn) {
  test::FittingBody& b = fittingBody("mh_female_average");
  const SketchOutline outline = outlineOf(b, SketchCategory::Skirt);
  const SketchGarment coarse = makeSketchGarment(*b.form, outline).value();
  const FittedGarment fitted = fitSketch(*b.form, outline).value();
  const float hips = b.levels.crotch + 0.05f * b.levels.stature, nearHem = coarse.hem + 30;
  const auto [hipWidth, hipDepth] = widthAndDepth(fitted.garment.mesh, hips);
  const auto [hemWidth, hemDepth] = widthAndDepth(fitted.garment.mesh, nearHem);
  // The sketch flares 110 mm each side by the hem: wider as drawn, and deeper as well, as cloth
  // falling free does, not flattened to the silhouette.
  EXPECT_GT(hemWidth, hipWidth + 150) << "width at the hips " << hipWidth << ", near the hem " << hemWidth;
  EXPECT_GT(hemDepth, hipDepth + 100) << "depth at the hips " << hipDepth << ", near the hem " << hemDepth;
}

constexpr float levelSpacingForTests = 20;  // the builder's grid of levels

// Vertices of `a` that are not on the surface of `b` (within `tolerance`), and their heights.
std::vector<float> movedHeights(const TriangleMesh& a, const TriangleMesh& b, float tolerance) {
  const auto distance = MeshDistanceQuery::create(b).value();
  std::vector<float> out;
  for (const Eigen::Vector3f& v : a.vertices)
    if (distance.distance(v) > tolerance) out.push_back(v.y());
  return out;
}

TEST(SketchEdit, MovingOneControlPointChangesOnlyTheGarmentWithinItsSegmentsReach) {
  test::FittingBody& b = fittingBody("mh_female_average");
  const SketchOutline before = outlineOf(b, SketchCategory::Skirt);
  const auto side = std::ranges::find_if(before.curves, [](const SketchCurve& c) { return c.segment == SketchSegment::Trunk && c.role == CurveRole::LowSide; });
  ASSERT_NE(side, before.curves.end());
  const std::size_t curve = std::size_t(side - before.curves.begin()), k = side->spline.controls.size() / 2;
  ASSERT_GE(k, 2u);
  SketchOutline after = before;
  const Point2 from = side->spline.controls[k];
  ASSERT_TRUE(moveControlPoint(after, {curve, k, from + Point2(-40, 0)}));
  // A Cardinal spline's point moves the four segments about it: from two points above to two below.
  const float reachHigh = side->spline.controls[k - 2].y(), reachLow = side->spline.controls[k + 2].y();

  const SketchGarment coarseBefore = makeSketchGarment(*b.form, before).value(), coarseAfter = makeSketchGarment(*b.form, after).value();
  const std::vector<float> coarseMoved = movedHeights(coarseAfter.garment.mesh, coarseBefore.garment.mesh, 0.01f);
  ASSERT_FALSE(coarseMoved.empty());
  for (float y : coarseMoved) EXPECT_TRUE(y > reachLow - 0.1f && y < reachHigh + 0.1f) << "a coarse vertex at " << y << " moved";
  EXPECT_GT(frontExtentAt(coarseBefore.garment, BodyPart::Torso, from.y())->first - frontExtentAt(coarseAfter.garment, BodyPart::Torso, from.y())->first, 30);

  // Refined, smoothing carries the change a little further: no more than one coarse level.
  const FittedGarment fineBefore = fitSketch(*b.form, before).value(), fineAfter = fitSketch(*b.form, after).value();
  for (float y : movedHeights(fineAfter.garment.mesh, fineBefore.garment.mesh, 0.5f))
    EXPECT_TRUE(y > reachLow - 20 && y < reachHigh + 20) << "a refined vertex at " << y << " moved";
}

// A cuff's control point moved down: the sleeve ends lower, and nothing but that sleeve's end
// changes -- not the garment's body, which hangs from the bust whatever the sleeves do.
TEST(SketchEdit, MovingACuffChangesOnlyThatSleevesEnd) {
  test::FittingBody& b = fittingBody("mh_male_average");
  const SketchOutline before = outlineOf(b, SketchCategory::Coat);
  const auto cuff = std::ranges::find_if(before.curves, [](const SketchCurve& c) { return c.segment == SketchSegment::LeftArm && c.role == CurveRole::BottomEdge; });
  ASSERT_NE(cuff, before.curves.end());
  SketchOutline after = before;
  const std::size_t curve = std::size_t(cuff - before.curves.begin()), k = cuff->spline.controls.size() / 2;
  ASSERT_TRUE(moveControlPoint(after, {curve, k, cuff->spline.controls[k] + Point2(0, 60)}));
  const SketchGarment a = makeSketchGarment(*b.form, before).value(), c = makeSketchGarment(*b.form, after).value();
  ASSERT_EQ(a.sleeveEnds.size(), 2u);
  const float highest = std::max(std::ranges::max(a.sleeveEnds), std::ranges::max(c.sleeveEnds)) + levelSpacingForTests;
  const std::vector<float> moved = movedHeights(c.garment.mesh, a.garment.mesh, 0.01f);
  ASSERT_FALSE(moved.empty()) << "the cuff moved nothing";
  for (float y : moved) EXPECT_LT(y, highest) << "a vertex at " << y << " mm moved";
}

TEST(SketchTension, SpansTheBodysHollowsAsTautAsItSays) {
  test::FittingBody& b = fittingBody("mh_male_average");
  SketchOutline taut = outlineOf(b, SketchCategory::Top), loose = taut;
  taut.tension = 1, loose.tension = 0;
  const TriangleMesh tautMesh = makeSketchGarment(*b.form, taut).value().garment.mesh, looseMesh = makeSketchGarment(*b.form, loose).value().garment.mesh;
  // Over the shoulder blades and the armpits' creases: the taut garment's section is shorter (it
  // spans the hollows as a tape does).
  const float y = b.levels.armpit + 40;
  float tautLength = 0, looseLength = 0;
  for (const body::Contour& c : body::meshSections(tautMesh).value()->section(body::SectionPlane::horizontal(y))) tautLength += body::perimeter(c.points);
  for (const body::Contour& c : body::meshSections(looseMesh).value()->section(body::SectionPlane::horizontal(y))) looseLength += body::perimeter(c.points);
  EXPECT_LT(tautLength, looseLength - 10) << "taut " << tautLength << " mm, loose " << looseLength << " mm";
}

TEST(SketchRecognition, FindsEachCategorysSidesEdgesAndSleeves) {
  test::FittingBody& b = fittingBody("mh_female_average");
  const auto has = [](const SketchOutline& o, SketchSegment s, CurveRole r) {
    return std::ranges::any_of(o.curves, [&](const SketchCurve& c) { return c.segment == s && c.role == r; });
  };
  for (SketchCategory category : {SketchCategory::Coat, SketchCategory::Skirt, SketchCategory::Dress, SketchCategory::Top}) {
    SCOPED_TRACE(categoryName(category));
    const SketchOutline o = outlineOf(b, category);
    EXPECT_TRUE(o.notes.empty()) << o.notes.front();
    EXPECT_TRUE(has(o, SketchSegment::Trunk, CurveRole::LowSide));
    EXPECT_TRUE(has(o, SketchSegment::Trunk, CurveRole::HighSide));
    EXPECT_TRUE(has(o, SketchSegment::Trunk, CurveRole::BottomEdge));
    EXPECT_EQ(has(o, SketchSegment::Trunk, CurveRole::TopEdge), category == SketchCategory::Dress);
    // The dress's straps: both edges of each.
    EXPECT_EQ(std::ranges::count_if(o.curves, [](const SketchCurve& c) { return c.role == CurveRole::Strap; }), category == SketchCategory::Dress ? 4 : 0);
    const bool sleeved = category == SketchCategory::Coat || category == SketchCategory::Top;
    for (SketchSegment arm : {SketchSegment::LeftArm, SketchSegment::RightArm})
      for (CurveRole r : {CurveRole::LowSide, CurveRole::HighSide, CurveRole::BottomEdge}) EXPECT_EQ(has(o, arm, r), sleeved) << segmentName(arm) << " " << roleName(r);
    for (const SketchCurve& c : o.curves) {
      // Outer sides stand away from the body; edges cross it, straps lie on it.
      const bool edge = c.role == CurveRole::BottomEdge || c.role == CurveRole::TopEdge || c.role == CurveRole::Strap;
      EXPECT_EQ(c.inner, edge) << segmentName(c.segment) << " " << roleName(c.role);
      // Control points evenly spaced.
      for (std::size_t i = 1; i < c.spline.controls.size(); ++i)
        EXPECT_NEAR((c.spline.controls[i] - c.spline.controls[i - 1]).norm(), controlSpacingMm, 0.5f * controlSpacingMm);
    }
  }
}

TEST(SketchRecognition, StrokesInAnyOrderAndDirectionGiveTheSameOutline) {
  test::FittingBody& b = fittingBody("mh_male_average");
  const Sketch drawn = drawnSketch(b, SketchCategory::Dress);
  Sketch reordered = drawn;
  std::ranges::reverse(reordered.strokes);
  for (Stroke& s : reordered.strokes) std::ranges::reverse(s.points);
  const SketchOutline a = recogniseSketch(drawn, *b.form).value(), c = recogniseSketch(reordered, *b.form).value();
  ASSERT_EQ(a.curves.size(), c.curves.size());
  for (std::size_t i = 0; i < a.curves.size(); ++i) {
    ASSERT_EQ(a.curves[i].role, c.curves[i].role);
    ASSERT_EQ(a.curves[i].spline.controls.size(), c.curves[i].spline.controls.size());
    for (std::size_t k = 0; k < a.curves[i].spline.controls.size(); ++k)
      EXPECT_LT((a.curves[i].spline.controls[k] - c.curves[i].spline.controls[k]).norm(), 2.0f) << "curve " << i << " point " << k;  // resampled from the other end
  }
}

TEST(SketchRecognition, ASideInPiecesWithGapsIsOneCurveAcrossThem) {
  test::FittingBody& b = fittingBody("mh_female_average");
  const scanstation::test::IntendedOutline intended = scanstation::test::intendedOutline(SketchCategory::Skirt, *b.form);
  Sketch sketch{SketchCategory::Skirt, {}};
  // The low side in three strokes, 40 mm apart; the others whole.
  const std::vector<Point2>& low = intended.sides[0];
  const std::size_t third = low.size() / 3;
  for (std::size_t from : {std::size_t(0), third + 2, 2 * third + 4}) sketch.strokes.push_back({{low.begin() + long(from), low.begin() + long(std::min(from + third - 2, low.size()))}, {}, {}});
  sketch.strokes.push_back({intended.sides[1], {}, {}});
  sketch.strokes.push_back({intended.edges[0], {}, {}});
  const SketchOutline o = recogniseSketch(sketch, *b.form).value();
  ASSERT_EQ(std::ranges::count_if(o.curves, [](const SketchCurve& c) { return c.role == CurveRole::LowSide; }), 1);
  const SketchCurve& curve = *std::ranges::find_if(o.curves, [](const SketchCurve& c) { return c.role == CurveRole::LowSide; });
  const std::vector<Point2> line = curve.spline.sample(2);
  for (const Point2& p : low)
    if (auto x = sideAt(line, CurveRole::LowSide, p.y())) {
      EXPECT_NEAR(*x, p.x(), 3.0f) << "at y " << p.y();
    }
}

void expectRefused(const Sketch& sketch, const test::FittingBody& b, const std::string& words) {
  auto outline = recogniseSketch(sketch, *b.form);
  ASSERT_FALSE(outline) << "expected a refusal mentioning '" << words << "'";
  EXPECT_NE(outline.error().message.find(words), std::string::npos) << outline.error().message;
}

TEST(SketchRecognition, StrokesThatMakeNoOutlineAreRefusedWithWhatEachWas) {
  test::FittingBody& b = fittingBody("mh_female_average");
  const float waist = b.levels.waist;
  expectRefused({SketchCategory::Top, {{{{10, waist}}, {}, {}}}}, b, "stroke 0 is a dot");
  expectRefused({SketchCategory::Top, {{{{3000, waist}, {3000, waist - 400}}, {}, {}}}}, b, "stroke 0 passes nowhere near the body");
  Stroke scribble;
  for (int i = 0; i < 40; ++i) scribble.points.emplace_back(float(i % 2 ? 80 : -80), waist + float(i) * 3);
  expectRefused({SketchCategory::Top, {scribble}}, b, "a scribble");
  Stroke loop;
  for (int i = 0; i <= 72; ++i) loop.points.emplace_back(60 * std::cos(float(i) * 0.0873f), waist + 60 * std::sin(float(i) * 0.0873f));
  expectRefused({SketchCategory::Top, {loop}}, b, "a loop");
  expectRefused({SketchCategory::Skirt, {{{{-250, waist - 200}, {250, waist - 205}}, {}, {}}}}, b, "no side");
  expectRefused({SketchCategory::Skirt, {}}, b, "no side");
}

// The intended skirt's lines sampled `perSegment` times per 10 mm, each point off by `jitter`.
Sketch denseSkirt(const test::FittingBody& b, int perSegment, float jitter) {
  const scanstation::test::IntendedOutline intended = scanstation::test::intendedOutline(SketchCategory::Skirt, *b.form);
  Sketch dense{SketchCategory::Skirt, {}};
  std::mt19937 random(3);
  std::normal_distribution<float> noise(0, jitter);
  for (const auto* lines : {&intended.sides, &intended.edges})
    for (const std::vector<Point2>& line : *lines) {
      Stroke s;
      for (std::size_t i = 1; i < line.size(); ++i)
        for (int k = 0; k < perSegment; ++k)
          s.points.push_back(line[i - 1] + (line[i] - line[i - 1]) * (float(k) / float(perSegment)) + Point2(noise(random), noise(random)));
      dense.strokes.push_back(std::move(s));
    }
  return dense;
}

std::size_t pointsOf(const Sketch& sketch) {
  std::size_t n = 0;
  for (const Stroke& s : sketch.strokes) n += s.points.size();
  return n;
}

// A fast digitiser on a slow hand: 100,000 points, each within a twentieth of a millimetre.
TEST(SketchRecognition, AHundredThousandPointsMakeAGarment) {
  test::FittingBody& b = fittingBody("mh_female_average");
  const Sketch dense = denseSkirt(b, 1200, 0.05f);
  ASSERT_GE(pointsOf(dense), 100000u);
  auto o = recogniseSketch(dense, *b.form);
  ASSERT_TRUE(o) << o.error().message;
  auto fitted = fitSketch(*b.form, *o, 1);
  EXPECT_TRUE(fitted) << fitted.error().message;
}

// Points a hundredth of a millimetre apart but each half a millimetre off: noise, not a line.
TEST(SketchRecognition, PointsFarNoisierThanTheyAreDenseAreRefusedAsScribbles) {
  test::FittingBody& b = fittingBody("mh_female_average");
  const Sketch noisy = denseSkirt(b, 1200, 0.5f);
  ASSERT_GE(pointsOf(noisy), 100000u);
  expectRefused(noisy, b, "a scribble");
}

TEST(SketchEdit, BadMovesAreRefused) {
  test::FittingBody& b = fittingBody("mh_female_average");
  SketchOutline o = outlineOf(b, SketchCategory::Skirt);
  EXPECT_FALSE(moveControlPoint(o, {o.curves.size(), 0, {0, 900}}));
  EXPECT_FALSE(moveControlPoint(o, {0, o.curves[0].spline.controls.size(), {0, 900}}));
  EXPECT_FALSE(moveControlPoint(o, {0, 0, {std::nanf(""), 900}}));
  EXPECT_FALSE(moveControlPoint(o, {0, 0, {0, 1e7f}}));
  EXPECT_FALSE(fitSketch(*b.form, o, 4));
  // Within the frame but far out of the body's reach: refused by the builder, naming the point.
  ASSERT_TRUE(moveControlPoint(o, {0, 1, {-4000, 900}}));
  auto far = makeSketchGarment(*b.form, o);
  ASSERT_FALSE(far);
  EXPECT_NE(far.error().message.find("control point 0:1"), std::string::npos) << far.error().message;
  EXPECT_NE(far.error().message.find("out of the body's reach"), std::string::npos) << far.error().message;
}

TEST(SketchFiles, TheOutlineIsWrittenAndReadBackWithTheGarment) {
  test::FittingBody& b = fittingBody("mh_female_average");
  const SketchOutline outline = outlineOf(b, SketchCategory::Dress);
  const FittedGarment fitted = fitSketch(*b.form, outline, 1).value();
  scanstation::test::TempFolder dir;
  ASSERT_TRUE(writeGarmentFiles(fitted.garment, {"body", std::nullopt}, dir.path()));
  const Garment read = readGarment(dir.path()).value();
  ASSERT_TRUE(read.sketch.has_value());
  EXPECT_EQ(read.sketch->category, SketchCategory::Dress);
  EXPECT_FLOAT_EQ(read.sketch->tension, outline.tension);
  EXPECT_EQ(read.sketch->notes, outline.notes);
  ASSERT_EQ(read.sketch->curves.size(), outline.curves.size());
  for (std::size_t i = 0; i < outline.curves.size(); ++i) {
    EXPECT_EQ(read.sketch->curves[i].segment, outline.curves[i].segment);
    EXPECT_EQ(read.sketch->curves[i].role, outline.curves[i].role);
    EXPECT_EQ(read.sketch->curves[i].inner, outline.curves[i].inner);
    EXPECT_FLOAT_EQ(read.sketch->curves[i].spline.tension, outline.curves[i].spline.tension);
    ASSERT_EQ(read.sketch->curves[i].spline.controls.size(), outline.curves[i].spline.controls.size());
    for (std::size_t k = 0; k < outline.curves[i].spline.controls.size(); ++k)
      EXPECT_EQ(read.sketch->curves[i].spline.controls[k], outline.curves[i].spline.controls[k]) << "kept as garment.json keeps them";
  }
}

}  // namespace
}  // namespace scanstation::garment
