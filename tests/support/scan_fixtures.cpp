#include "scan_fixtures.hpp"

#include <cmath>
#include <mutex>
#include <numbers>
#include <random>
#include <unordered_map>

namespace scanstation::test {

RigDefinition rigWithGroups(const RigDefinition& rig, const std::vector<std::size_t>& groups) {
  RigDefinition out = rig;
  out.schedule.clear();
  out.heads.clear();
  for (std::size_t g : groups) {
    out.schedule.push_back(rig.schedule.at(g));
    for (const auto& id : rig.schedule.at(g)) out.heads.push_back(*rig.findHead(id));
  }
  return out;
}

Result<std::vector<HeadCapture>> synthesiseCaptures(const RigDefinition& rig, const SynthScene& scene,
                                                    const SynthOptions& options) {
  std::vector<HeadCapture> captures;
  for (const Head& head : rig.heads) {
    if (options.droppedHeads.contains(head.id)) continue;
    captures.push_back({head.id, std::vector<GrayImage>(std::size_t(rig.patterns.frameCount()))});
  }
  std::mutex mutex;
  auto report = ScanSynthesiser(scene, options).render(rig, [&](const RecordingWriter::FrameInfo& info, GrayImage&& image) -> Status {
    std::lock_guard lock(mutex);
    const auto it = std::ranges::find(captures, info.headId, &HeadCapture::headId);
    it->frames[info.index] = std::move(image);
    return {};
  });
  if (!report) return fail(report.error());
  return captures;
}

CloudAccuracy measureAccuracy(const PointCloud& cloud, const MeshDistanceQuery& truth) {
  CloudAccuracy a;
  a.points = cloud.points.size();
  double sumSquares = 0;
  std::size_t beyond = 0;
  std::vector<float> distances;
  distances.reserve(cloud.points.size());
  for (const auto& p : cloud.points) {
    const double d = truth.distance(p.position);
    distances.push_back(float(d));
    sumSquares += d * d;
    beyond += d > 5;
    a.maxMm = std::max(a.maxMm, d);
  }
  if (a.points > 0) {
    std::ranges::nth_element(distances, distances.begin() + std::ptrdiff_t(distances.size() / 2));
    a.medianMm = distances[distances.size() / 2];
    a.rmsMm = std::sqrt(sumSquares / double(a.points));
    a.fractionBeyond5Mm = double(beyond) / double(a.points);
  }
  return a;
}

namespace {

constexpr float kMinCosine = 0.34f;  // 70 degrees
constexpr float kFloorBandMm = 15;

struct CellHash {
  std::size_t operator()(const Eigen::Vector3i& c) const {
    return std::size_t(c.x()) * 73856093u ^ std::size_t(c.y()) * 19349663u ^ std::size_t(c.z()) * 83492791u;
  }
};

bool facesAndSees(const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Pose& pose, const CameraModel& model,
                  const SynthScene& scene) {
  const Eigen::Vector3f centre = pose.translation.cast<float>();
  const Eigen::Vector3f toCentre = centre - p;
  if (n.dot(toCentre) < kMinCosine * toCentre.norm()) return false;
  const auto pixel = model.project(pose.applyInverse(p.cast<double>()));
  if (!pixel || !model.contains(*pixel)) return false;
  return !scene.occluded(p + 0.05f * n, centre);
}

}  // namespace

SurfaceCoverage measureCoverage(const PointCloud& cloud, const TriangleMesh& body, const SynthScene& scene,
                                const RigDefinition& rig, const SynthOptions& synthesised, float radiusMm, std::size_t samples,
                                std::vector<Eigen::Vector3f>* uncovered) {
  std::unordered_map<Eigen::Vector3i, std::vector<Eigen::Vector3f>, CellHash> grid;
  auto cellOf = [&](const Eigen::Vector3f& p) { return Eigen::Vector3i((p / radiusMm).array().floor().cast<int>()); };
  for (const auto& p : cloud.points) grid[cellOf(p.position)].push_back(p.position);

  std::vector<double> cumulativeArea;
  double area = 0;
  for (const auto& t : body.triangles) {
    area += 0.5 * double((body.vertices[t[1]] - body.vertices[t[0]]).cross(body.vertices[t[2]] - body.vertices[t[0]]).norm());
    cumulativeArea.push_back(area);
  }
  const float hairline = body.bounds().max.y() - float(synthesised.hairDepthMm);
  std::mt19937_64 random(12345);
  std::uniform_real_distribution<double> uniform(0, 1);
  SurfaceCoverage coverage;
  std::size_t covered = 0;
  for (std::size_t s = 0; s < samples; ++s) {
    const auto t = body.triangles[std::size_t(std::ranges::lower_bound(cumulativeArea, uniform(random) * area) - cumulativeArea.begin())];
    double a = uniform(random), b = uniform(random);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Eigen::Vector3f& v0 = body.vertices[t[0]];
    const Eigen::Vector3f p = v0 + float(a) * (body.vertices[t[1]] - v0) + float(b) * (body.vertices[t[2]] - v0);
    const Eigen::Vector3f n = (body.vertices[t[1]] - v0).cross(body.vertices[t[2]] - v0).normalized();
    if (p.y() < kFloorBandMm || p.y() > hairline) continue;
    const bool usable = std::ranges::any_of(rig.heads, [&](const Head& head) {
      return facesAndSees(p, n, head.worldFromCamera, head.camera.model, scene) &&
             facesAndSees(p, n, head.worldFromProjector(), head.projector.model, scene);
    });
    if (!usable) continue;
    ++coverage.visibleSamples;
    const Eigen::Vector3i c = cellOf(p);
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) {
          const auto it = grid.find(c + Eigen::Vector3i(dx, dy, dz));
          if (it == grid.end()) continue;
          found = std::ranges::any_of(it->second, [&](const Eigen::Vector3f& q) { return (q - p).squaredNorm() <= radiusMm * radiusMm; });
        }
    covered += found;
    if (!found && uncovered != nullptr) uncovered->push_back(p);
  }
  if (coverage.visibleSamples > 0) coverage.coveredFraction = double(covered) / double(coverage.visibleSamples);
  return coverage;
}

std::vector<std::uint8_t> exposedVertices(const TriangleMesh& mesh, const SynthScene& scene) {
  std::vector<Eigen::Vector3f> normals(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    for (std::uint32_t v : t) normals[v] += n;
  }
  constexpr int ringRays = 16;
  std::vector<std::uint8_t> exposed(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (normals[i].squaredNorm() == 0) continue;
    const Eigen::Vector3f n = normals[i].normalized(), a = n.unitOrthogonal(), b = n.cross(a);
    for (int r = 0; r <= ringRays && !exposed[i]; ++r) {
      Eigen::Vector3f d = n;
      if (r > 0) {  // alternately 27 and 45 degrees off the normal (tan = 0.5, 1), round it
        const float angle = 2 * std::numbers::pi_v<float> * float(r - 1) / ringRays, tilt = r % 2 ? 0.5f : 1.0f;
        d = (n + tilt * (std::cos(angle) * a + std::sin(angle) * b)).normalized();
      }
      const Eigen::Vector3f from = mesh.vertices[i] + 0.5f * d;
      exposed[i] = !scene.occluded(from, from + 3000.0f * d);
    }
  }
  return exposed;
}

double fractionWithin(const TriangleMesh& mesh, const MeshDistanceQuery& surface, float radiusMm, const std::vector<std::uint8_t>* among) {
  std::size_t counted = 0, within = 0;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (among && !(*among)[i]) continue;
    ++counted;
    within += surface.distance(mesh.vertices[i]) <= radiusMm;
  }
  return counted ? double(within) / double(counted) : 0.0;
}

}  // namespace scanstation::test
