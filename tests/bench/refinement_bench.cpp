// Refining a garment-sized mesh (a noisy open sleeve of 20,480 triangles): HC smoothing, two Loop
// levels, and both in a row as a garment is refined.
// Target (issue 5, on the 2-core reference machine): smoothing + two Loop levels < 100 ms.

#include <benchmark/benchmark.h>

#include "scanstation/mesh/loop_subdivision.hpp"
#include "scanstation/mesh/mesh_smoothing.hpp"

#include "tube_mesh.hpp"

namespace scanstation {
namespace {

TriangleMesh sleeve() { return test::openTube({.around = 160, .rings = 64, .radialNoiseMm = 0.5f}); }

// Each run smooths a fresh copy (copying 10k vertices is a few microseconds of the figure).
void hcSmoothing(benchmark::State& state) {
  const TriangleMesh input = sleeve();
  for (auto _ : state) {
    TriangleMesh mesh = input;
    if (!smoothMesh(mesh, {.iterations = 5})) state.SkipWithError("smoothing failed");
    benchmark::DoNotOptimize(mesh.vertices.data());
  }
  state.counters["triangles"] = double(input.triangles.size());
}

void loopTwoLevels(benchmark::State& state) {
  const TriangleMesh input = sleeve();
  std::size_t triangles = 0;
  for (auto _ : state) {
    auto fine = loopSubdivide(input, 2);
    if (!fine) state.SkipWithError("subdivision failed");
    triangles = fine ? fine->mesh.triangles.size() : 0;
  }
  state.counters["triangles_out"] = double(triangles);
}

void smoothingThenLoopTwoLevels(benchmark::State& state) {
  const TriangleMesh input = sleeve();
  for (auto _ : state) {
    TriangleMesh mesh = input;
    if (!smoothMesh(mesh, {.iterations = 5})) state.SkipWithError("smoothing failed");
    auto fine = loopSubdivide(mesh, 2);
    if (!fine) state.SkipWithError("subdivision failed");
    benchmark::DoNotOptimize(fine);
  }
}

BENCHMARK(hcSmoothing)->Unit(benchmark::kMillisecond);
BENCHMARK(loopTwoLevels)->Unit(benchmark::kMillisecond);
BENCHMARK(smoothingThenLoopTwoLevels)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace scanstation

BENCHMARK_MAIN();
