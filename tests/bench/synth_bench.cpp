// Synthesising a whole recording (ray casting, shading, noise, PNG encoding, writing) of a
// shipped body, for the test rig and the station's default 12-head rig.
// Targets (issue 2, on the 2-core reference machine): test rig < 5 s, default rig < 30 s,
// peak memory < 2 GB (reported as the peak_rss_mb counter).

#include <benchmark/benchmark.h>

#include <filesystem>

#include "peak_memory.hpp"

#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/rig/rig_toml.hpp"
#include "scanstation/simulators/scan_synthesiser.hpp"

namespace scanstation {
namespace {

const std::filesystem::path kSource = SCANSTATION_SOURCE_DIR;

void synthesise(benchmark::State& state, const char* rigFile) {
  const auto rig = loadRigToml(kSource / "config/rigs" / rigFile).value();
  const auto body = readObj(kSource / "tests/data/bodies/mh_male_average/body.obj").value();
  const auto out = std::filesystem::temp_directory_path() / ("scanstation-bench-" + std::to_string(::getpid()));
  std::size_t frames = 0;
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    // The scene (BVH) is built per scan too: that is what a synthesised scan costs.
    auto scene = SynthScene::create(body, float(rig.volume.radiusMm) + 100).value();
    auto writer = RecordingWriter::create(out, rig, "scanstation_bench").value();
    auto report = ScanSynthesiser(scene, SynthOptions{}).render(rig, writer);
    if (!report || !writer.finish()) state.SkipWithError("synthesis failed");
    frames = report ? report->frames : 0;
  }
  std::filesystem::remove_all(out);
  state.counters["frames"] = double(frames);
  state.counters["peak_rss_mb"] = bench::peakRssMb();
}

BENCHMARK_CAPTURE(synthesise, test_rig, "tc2-12-test.toml")->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK_CAPTURE(synthesise, default_rig, "tc2-12.toml")->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace scanstation

BENCHMARK_MAIN();
