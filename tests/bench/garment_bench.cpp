// Each library garment on a default body (the semantic body of the shipped average male, about
// 41k faces): the coarse pattern, its refinement (HC smoothing and two Loop levels), the
// penetration pass on the refined garment, and the dressed scene (body + garment) as glb.
// Targets (issue 5, 2-core reference machine): coarse under 20 ms, refined under 100 ms,
// penetration under 20 ms, glb export under 50 ms.
//
// And each category of sketched garment (issue 6) from a hand-drawn strokes document (JSON text, as
// the touch screen sends it): to the coarse garment, the preview (under 30 ms); to the refined
// garment, two Loop levels and the penetration pass (under 250 ms); one control point dragged,
// the coarse garment rebuilt (under 30 ms: a drag at 30 Hz). The library patterns above are the
// baseline in the same run. Each sketch is fitted to the mesh body and to a scan of it (the test
// rig's, synthesised and processed first): the daemon dresses scans, whose surfaces are larger.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <optional>

#include "drawn_sketches.hpp"
#include "fitting_bodies.hpp"
#include "scanstation/body/semantic_body.hpp"
#include "scanstation/garment/fit.hpp"
#include "scanstation/garment/sketch_garment.hpp"
#include "scanstation/mesh/loop_subdivision.hpp"
#include "scanstation/mesh/mesh_smoothing.hpp"
#include "scanstation/server/body_glb.hpp"

namespace scanstation::garment {
namespace {

// The library patterns' body; the sketches are also fitted to a scan of it, the body the station has.
constexpr const char* kMeshBody = "mh_male_average";
constexpr const char* kBodies[] = {kMeshBody, "scan:mh_male_average"};
test::FittingBody& meshBody() { return test::fittingBody(kMeshBody); }

const GarmentSpec& garmentOf(const benchmark::State& state) { return garmentLibrary()[std::size_t(state.range(0))]; }
Parameters defaults(const GarmentSpec& g, int density) {
  return resolveParameters(g, meshBody().form->levels(), {{"density", float(density)}}).value();
}

void coarsePattern(benchmark::State& state) {
  const GarmentSpec& g = garmentOf(state);
  const Parameters p = defaults(g, 0);
  std::size_t triangles = 0;
  for (auto _ : state) triangles = makePattern(*meshBody().form, g, p).value().mesh.triangles.size();
  state.SetLabel(g.name);
  state.counters["triangles"] = double(triangles);
}

void refinedTwoLevels(benchmark::State& state) {
  const GarmentSpec& g = garmentOf(state);
  const Garment pattern = makePattern(*meshBody().form, g, defaults(g, 2)).value();
  std::size_t triangles = 0;
  for (auto _ : state) {
    TriangleMesh mesh = pattern.mesh;
    SmoothingOptions smoothing;
    smoothing.fixed.assign(pattern.hanging.begin(), pattern.hanging.end());
    if (!smoothMesh(mesh, smoothing)) state.SkipWithError("smoothing failed");
    triangles = loopSubdivide(mesh, 2, LoopBoundaryRule::Midpoint, pattern.hanging).value().mesh.triangles.size();
  }
  state.SetLabel(g.name);
  state.counters["triangles"] = double(triangles);
}

// The penetration pass alone, on the garment as fitted at `range(1)` Loop levels.
void penetrationPass(benchmark::State& state) {
  const GarmentSpec& g = garmentOf(state);
  const Parameters p = defaults(g, int(state.range(1)));
  const Garment fitted = fitGarment(*meshBody().form, g, p).value().garment;
  const Layer body{&meshBody().body.surface.mesh, &meshBody().form->distance(), coveredVertices(*meshBody().form, g, p)};
  for (auto _ : state) {
    TriangleMesh mesh = fitted.mesh;
    if (!resolvePenetration(mesh, body, 2.0f)) state.SkipWithError("penetration failed");
  }
  state.SetLabel(g.name);
  state.counters["triangles"] = double(fitted.mesh.triangles.size());
}

void sceneGlb(benchmark::State& state) {
  const GarmentSpec& g = garmentOf(state);
  const Garment fitted = fitGarment(*meshBody().form, g, defaults(g, int(state.range(1)))).value().garment;
  const Scene scene{{server::bodySceneMesh(meshBody().body.surface), server::garmentSceneMesh(fitted)}};
  std::size_t bytes = 0;
  for (auto _ : state) bytes = sceneToGlb(scene).value().size();
  state.SetLabel(g.name);
  state.counters["glb_mb"] = double(bytes) / 1e6;
}

constexpr SketchCategory categories[] = {SketchCategory::Coat, SketchCategory::Skirt, SketchCategory::Dress, SketchCategory::Top};

// The body a sketch benchmark fits to: range(1), an index into kBodies.
const DressForm& sketchForm(const benchmark::State& state) { return *test::fittingBody(kBodies[state.range(1)]).form; }

// The category's sketch, drawn by hand round the body, as the JSON the touch screen sends.
std::string strokesOf(benchmark::State& state) {
  const SketchCategory c = categories[state.range(0)];
  state.SetLabel(std::string(categoryName(c)) + " on " + kBodies[state.range(1)]);
  return sketchToJson(scanstation::test::handDrawn(c, scanstation::test::intendedOutline(c, sketchForm(state)), 7));
}

// The category's strokes to a garment by `fit`, timed from the JSON: parsing and recognition too.
template <class Fit>
void sketchTo(benchmark::State& state, Fit fit) {
  const std::string strokes = strokesOf(state);
  const DressForm& form = sketchForm(state);
  std::size_t triangles = 0;
  for (auto _ : state) {
    const SketchOutline outline = recogniseSketch(parseSketch(strokes).value(), form).value();
    triangles = fit(form, outline).value().garment.mesh.triangles.size();
  }
  state.counters["triangles"] = double(triangles);
}
// The coarse garment alone (what a drag rebuilds, below).
void sketchToCoarse(benchmark::State& state) {
  sketchTo(state, [](const DressForm& f, const SketchOutline& o) { return makeSketchGarment(f, o); });
}
// What the daemon stores at a density: the coarse garment subdivided, then its penetration pass.
// Density 0 is the touch UI's preview, 2 the refined garment.
void sketchToPreview(benchmark::State& state) {
  sketchTo(state, [](const DressForm& f, const SketchOutline& o) { return fitSketch(f, o, 0); });
}
void sketchToRefined(benchmark::State& state) {
  sketchTo(state, [](const DressForm& f, const SketchOutline& o) { return fitSketch(f, o, 2); });
}

// A drag: the middle control point of the garment's low side, 2 mm further out each frame.
void controlPointDrag(benchmark::State& state) {
  const DressForm& form = sketchForm(state);
  SketchOutline outline = recogniseSketch(parseSketch(strokesOf(state)).value(), form).value();
  const auto side = std::ranges::find_if(outline.curves, [](const SketchCurve& c) { return c.segment == SketchSegment::Trunk && c.role == CurveRole::LowSide; });
  const std::size_t curve = std::size_t(side - outline.curves.begin()), point = side->spline.controls.size() / 2;
  const body::Point2 start = side->spline.controls[point];
  int frame = 0;
  for (auto _ : state) {
    if (!moveControlPoint(outline, {curve, point, start + body::Point2(-2.0f * float(frame++ % 20), 0)})) state.SkipWithError("move refused");
    if (!makeSketchGarment(form, outline)) state.SkipWithError("rebuild failed");
  }
}

void eachCategoryOnEachBody(benchmark::internal::Benchmark* b) {
  for (std::int64_t body = 0; body < 2; ++body)
    for (std::int64_t c = 0; c < 4; ++c) b->Args({c, body});
}

void eachGarment(benchmark::internal::Benchmark* b) {
  for (std::size_t g = 0; g < garmentLibrary().size(); ++g) b->Arg(std::int64_t(g));
}
void eachGarmentAtDensities(benchmark::internal::Benchmark* b) {
  for (std::size_t g = 0; g < garmentLibrary().size(); ++g)
    for (int levels : {1, 2}) b->Args({std::int64_t(g), levels});
}

BENCHMARK(coarsePattern)->Apply(eachGarment)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(refinedTwoLevels)->Apply(eachGarment)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(penetrationPass)->Apply(eachGarmentAtDensities)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(sceneGlb)->Apply(eachGarmentAtDensities)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(sketchToCoarse)->Apply(eachCategoryOnEachBody)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(sketchToPreview)->Apply(eachCategoryOnEachBody)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(sketchToRefined)->Apply(eachCategoryOnEachBody)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(controlPointDrag)->Apply(eachCategoryOnEachBody)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace scanstation::garment

BENCHMARK_MAIN();
