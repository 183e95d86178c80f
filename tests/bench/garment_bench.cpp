// Each library garment on a default body (the semantic body of the shipped average male, about
// 41k faces): the coarse pattern, its refinement (HC smoothing and two Loop levels), the
// penetration pass on the refined garment, and the dressed scene (body + garment) as glb.
// Targets (issue 5, 2-core reference machine): coarse under 20 ms, refined under 100 ms,
// penetration under 20 ms, glb export under 50 ms.

#include <benchmark/benchmark.h>

#include <optional>

#include "scanstation/body/semantic_body.hpp"
#include "scanstation/garment/fit.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/mesh/loop_subdivision.hpp"
#include "scanstation/mesh/mesh_smoothing.hpp"
#include "scanstation/server/body_glb.hpp"

namespace scanstation::garment {
namespace {

struct Fixture {
  body::SemanticBody body;
  std::optional<DressForm> form;

  static Fixture& get() {
    static Fixture f = [] {
      Fixture fixture;
      const TriangleMesh mesh = readObj(SCANSTATION_SOURCE_DIR "/tests/data/bodies/mh_male_average/body.obj").value();
      fixture.body = body::buildSemanticBody(*body::meshSections(mesh).value(), {}).value();
      const BodyLevels levels = bodyLevels(body::keyLevelsOf(fixture.body.segmentation), fixture.body.measurements).value();
      fixture.form.emplace(DressForm::create(fixture.body.surface, levels).value());
      return fixture;
    }();
    return f;
  }
};

const GarmentSpec& garmentOf(const benchmark::State& state) { return garmentLibrary()[std::size_t(state.range(0))]; }
Parameters defaults(const GarmentSpec& g, int density) {
  return resolveParameters(g, Fixture::get().form->levels(), {{"density", float(density)}}).value();
}

void coarsePattern(benchmark::State& state) {
  const GarmentSpec& g = garmentOf(state);
  const Parameters p = defaults(g, 0);
  std::size_t triangles = 0;
  for (auto _ : state) triangles = makePattern(*Fixture::get().form, g, p).value().mesh.triangles.size();
  state.SetLabel(g.name);
  state.counters["triangles"] = double(triangles);
}

void refinedTwoLevels(benchmark::State& state) {
  const GarmentSpec& g = garmentOf(state);
  const Garment pattern = makePattern(*Fixture::get().form, g, defaults(g, 2)).value();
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
  const Garment fitted = fitGarment(*Fixture::get().form, g, p).value().garment;
  const Layer body{&Fixture::get().body.surface.mesh, &Fixture::get().form->distance(), coveredVertices(*Fixture::get().form, g, p)};
  for (auto _ : state) {
    TriangleMesh mesh = fitted.mesh;
    if (!resolvePenetration(mesh, body, 2.0f)) state.SkipWithError("penetration failed");
  }
  state.SetLabel(g.name);
  state.counters["triangles"] = double(fitted.mesh.triangles.size());
}

void sceneGlb(benchmark::State& state) {
  const GarmentSpec& g = garmentOf(state);
  const Garment fitted = fitGarment(*Fixture::get().form, g, defaults(g, int(state.range(1)))).value().garment;
  const Scene scene{{server::bodySceneMesh(Fixture::get().body.surface), server::garmentSceneMesh(fitted)}};
  std::size_t bytes = 0;
  for (auto _ : state) bytes = sceneToGlb(scene).value().size();
  state.SetLabel(g.name);
  state.counters["glb_mb"] = double(bytes) / 1e6;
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

}  // namespace
}  // namespace scanstation::garment

BENCHMARK_MAIN();
