#pragma once
// Scans of known truth for testing and benchmarking the cloud: synthesised into memory, and
// measured against the mesh they came from.

#include <vector>

#include "scanstation/fusion/scan_processor.hpp"
#include "scanstation/mesh/mesh_distance.hpp"
#include "scanstation/simulators/scan_synthesiser.hpp"

namespace scanstation::test {

// The rig with only the heads of the given schedule groups (a faster scan at full resolution).
RigDefinition rigWithGroups(const RigDefinition& rig, const std::vector<std::size_t>& groups);

// Every head's frames, rendered straight into memory.
Result<std::vector<HeadCapture>> synthesiseCaptures(const RigDefinition& rig, const SynthScene& scene,
                                                    const SynthOptions& options);

struct CloudAccuracy {
  std::size_t points = 0;
  double rmsMm = 0;
  double medianMm = 0;
  double fractionBeyond5Mm = 0;
  double maxMm = 0;
};
CloudAccuracy measureAccuracy(const PointCloud& cloud, const MeshDistanceQuery& truth);

// The share of the body's surface that some head of `rig` can use (its camera sees it and its
// own projector lights it, both at less than 70 degrees from the normal, above the floor band
// and below the hair, which the synthesiser makes too dark to decode, as real hair is) that
// has a cloud point within `radiusMm`. `samples` area-weighted points of the body.
struct SurfaceCoverage {
  std::size_t visibleSamples = 0;
  double coveredFraction = 0;
};
SurfaceCoverage measureCoverage(const PointCloud& cloud, const TriangleMesh& body, const SynthScene& scene,
                                const RigDefinition& rig, const SynthOptions& synthesised, float radiusMm, std::size_t samples,
                                std::vector<Eigen::Vector3f>* uncovered = nullptr);

// Which of a mesh's vertices lie on its outer surface: some ray from the vertex, up to 45
// degrees off its normal, escapes the body and the platform. Not the insides of the mouth, the
// ear canals, the eye sockets or between the toes, which no scan and no outer surface can reach.
std::vector<std::uint8_t> exposedVertices(const TriangleMesh& mesh, const SynthScene& scene);

// How many of `mesh`'s vertices (of those flagged in `among`, if given) lie within `radiusMm`
// of `surface`.
double fractionWithin(const TriangleMesh& mesh, const MeshDistanceQuery& surface, float radiusMm,
                      const std::vector<std::uint8_t>* among = nullptr);

}  // namespace scanstation::test
