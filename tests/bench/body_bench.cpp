// From the fused cloud of the default 12-head rig to the semantic body with measurements, side by
// side with the textbook watertight reconstruction of the same cloud (PCL's screened Poisson,
// depth 9). Targets (issue 4, 2-core reference machine): ours under 300 ms and at least 10x
// faster than the baseline; both meshes' distance to the source is reported, for all of the
// source's vertices and for those on its outer surface (not inside the mouth, ears, eye sockets).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>

#include "peak_memory.hpp"
#include "poisson_baseline.hpp"
#include "scan_fixtures.hpp"
#include "scanstation/body/semantic_body.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation {
namespace {

const std::filesystem::path kSource = SCANSTATION_SOURCE_DIR;

struct Fixture {
  TriangleMesh body;
  std::vector<std::uint8_t> exposed;  // the body's outer-surface vertices
  PointCloud cloud;

  static Fixture& get() {
    static Fixture fixture = [] {
      Fixture f;
      const RigDefinition rig = loadRigToml(kSource / "config/rigs/tc2-12.toml").value();
      f.body = readObj(kSource / "tests/data/bodies/mh_male_average/body.obj").value();
      auto scene = SynthScene::create(f.body, 700).value();
      f.exposed = test::exposedVertices(f.body, scene);
      auto captures = test::synthesiseCaptures(rig, scene, SynthOptions{}).value();
      ScanProcessor processor(rig);
      f.cloud = processor.process(captures).value().cloud;
      return f;
    }();
    return fixture;
  }
};

// How far the source's vertices are from a reconstructed mesh.
void setDistanceCounters(benchmark::State& state, const TriangleMesh& mesh) {
  const auto query = MeshDistanceQuery::create(mesh).value();
  std::vector<float> d;
  for (const Eigen::Vector3f& v : Fixture::get().body.vertices) d.push_back(query.closest(v).distance);
  std::ranges::sort(d);
  state.counters["source_within_2mm_pct"] = 100.0 * double(std::ranges::lower_bound(d, 2.0f) - d.begin()) / double(d.size());
  state.counters["outer_within_2mm_pct"] = 100.0 * test::fractionWithin(Fixture::get().body, query, 2.0f, &Fixture::get().exposed);
  state.counters["source_median_mm"] = d[d.size() / 2];
  state.counters["source_p95_mm"] = d[d.size() * 95 / 100];
  state.counters["cloud_points"] = double(Fixture::get().cloud.points.size());
  state.counters["triangles"] = double(mesh.triangles.size());
  state.counters["peak_rss_mb"] = bench::peakRssMb();
}

void BM_SemanticBody(benchmark::State& state) {
  const PointCloud& cloud = Fixture::get().cloud;
  Result<body::SemanticBody> built;
  for (auto _ : state) {
    auto sections = body::cloudSections(cloud).value();
    built = body::buildSemanticBody(*sections, {});
    if (!built) state.SkipWithError(built.error().message.c_str());
  }
  if (built) setDistanceCounters(state, built->surface.mesh);
}
BENCHMARK(BM_SemanticBody)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_PoissonBaseline(benchmark::State& state) {
  const PointCloud& cloud = Fixture::get().cloud;
  Result<TriangleMesh> mesh;
  for (auto _ : state) {
    mesh = bench::poissonReconstruct(cloud, {});
    if (!mesh) state.SkipWithError(mesh.error().message.c_str());
  }
  if (mesh) setDistanceCounters(state, *mesh);
}
BENCHMARK(BM_PoissonBaseline)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace scanstation

BENCHMARK_MAIN();
