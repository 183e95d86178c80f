// From the frames of the default 12-head rig (already in memory) to the fused, cleaned cloud
// with normals, side by side with the textbook unorganised pipeline on the same frames:
// the same decoding and triangulation, then the heads' points merged and put through PCL's
// StatisticalOutlierRemoval (k = 30) and NormalEstimationOMP (k = 30).
// Targets (issue 3, 2-core reference machine): ours under 1.0 s, at least 10x faster than
// the baseline at equal or better accuracy, peak memory under 2 GB.

#include <benchmark/benchmark.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_types.h>

#include <filesystem>

#include "peak_memory.hpp"

#include "scan_fixtures.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation {
namespace {

const std::filesystem::path kSource = SCANSTATION_SOURCE_DIR;

// One scan of a shipped body on the default rig at the synthesiser's default noise, shared by
// both benchmarks so that they see the very same frames.
struct Fixture {
  RigDefinition rig;
  TriangleMesh body;
  std::vector<HeadCapture> captures;
  std::unique_ptr<ScanProcessor> processor;
  std::vector<HeadTriangulator> triangulators;  // for the baseline, built once as ours are
  std::unique_ptr<MeshDistanceQuery> truth;

  static Fixture& get() {
    static Fixture fixture = [] {
      Fixture f;
      f.rig = loadRigToml(kSource / "config/rigs/tc2-12.toml").value();
      f.body = readObj(kSource / "tests/data/bodies/mh_male_average/body.obj").value();
      auto scene = SynthScene::create(f.body, 700).value();
      f.captures = test::synthesiseCaptures(f.rig, scene, SynthOptions{}).value();
      f.processor = std::make_unique<ScanProcessor>(f.rig);
      for (const auto& capture : f.captures) f.triangulators.emplace_back(*f.rig.findHead(capture.headId));
      f.truth = std::make_unique<MeshDistanceQuery>(MeshDistanceQuery::create(f.body).value());
      return f;
    }();
    return fixture;
  }
};

void setAccuracyCounters(benchmark::State& state, const PointCloud& cloud) {
  const auto accuracy = test::measureAccuracy(cloud, *Fixture::get().truth);
  state.counters["points"] = double(accuracy.points);
  state.counters["rms_mm"] = accuracy.rmsMm;
  state.counters["median_mm"] = accuracy.medianMm;
  state.counters["beyond_5mm_pct"] = 100 * accuracy.fractionBeyond5Mm;
  state.counters["peak_rss_mb"] = bench::peakRssMb();
}

void ours(benchmark::State& state) {
  Fixture& f = Fixture::get();
  ProcessedScan scan;
  for (auto _ : state) scan = f.processor->process(f.captures).value();
  const StageTimes& t = scan.report.times;
  state.counters["decode_ms"] = t.decodeMs;
  state.counters["triangulate_ms"] = t.triangulateMs;
  state.counters["clean_ms"] = t.cleanMs + t.floorMs;
  state.counters["fuse_ms"] = t.fuseMs;
  setAccuracyCounters(state, scan.cloud);
}

void textbookPcl(benchmark::State& state) {
  Fixture& f = Fixture::get();
  PointCloud result;
  for (auto _ : state) {
    // The same decoding and triangulation as ours, the same floor and volume crop...
    pcl::PointCloud<pcl::PointXYZ>::Ptr merged(new pcl::PointCloud<pcl::PointXYZ>);
    for (std::size_t h = 0; h < f.captures.size(); ++h) {
      const Head& head = *f.rig.findHead(f.captures[h].headId);
      const auto codes = decodeHead(f.rig, head, f.captures[h].frames).value();
      const auto cloud = f.triangulators[h].triangulate(codes);
      for (std::size_t i = 0; i < cloud.points.size(); ++i) {
        const Eigen::Vector3f& p = cloud.points[i];
        if (!cloud.isValid(i) || p.y() < 10 || std::hypot(p.x(), p.z()) > f.rig.volume.radiusMm) continue;
        merged->push_back({p.x(), p.y(), p.z()});
      }
    }
    // ... then the unorganised textbook steps.
    pcl::PointCloud<pcl::PointXYZ>::Ptr kept(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(merged);
    sor.setMeanK(30);
    sor.setStddevMulThresh(1.0);
    sor.filter(*kept);
    pcl::PointCloud<pcl::Normal> normals;
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(2);
    estimation.setInputCloud(kept);
    estimation.setKSearch(30);
    estimation.compute(normals);
    result.points.clear();
    for (std::size_t i = 0; i < kept->size(); ++i) {
      const auto& p = (*kept)[i];
      const auto& n = normals[i];
      result.points.push_back({{p.x, p.y, p.z}, {n.normal_x, n.normal_y, n.normal_z}, 1.f, 0});
    }
  }
  setAccuracyCounters(state, result);
}

BENCHMARK(ours)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(textbookPcl)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace scanstation

BENCHMARK_MAIN();
