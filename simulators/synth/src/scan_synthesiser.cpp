#include "scanstation/simulators/scan_synthesiser.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "scanstation/common/parallel.hpp"

namespace scanstation {
namespace {

constexpr double kReferenceExposureUs = 8000;
constexpr double kReferenceDistanceMm = 1000;
constexpr float kShadowRayOffsetMm = 0.05f;

struct GroupProjector {
  Pose worldFromProjector;
  CameraModel model;
};

// One projector's light on one camera pixel.
struct Light {
  float u;           // projector column that lights the point
  float irradiance;  // cos(theta) (1 m / d)^2
  std::uint32_t projector;
};

// Everything about a head's view that does not change from frame to frame.
struct HeadView {
  std::vector<float> albedo;         // per pixel; 0 where the ray meets nothing
  std::vector<std::uint32_t> first;  // lights of pixel i are lights[first[i] .. first[i+1])
  std::vector<Light> lights;
};

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A standard normal deviate from one hash: the sum of four 16-bit uniforms (Irwin-Hall),
// rescaled to unit variance. Close enough to Gaussian for sensor noise, and cheap.
float gaussianFromHash(std::uint64_t h) {
  const float sum = float(h & 0xffff) + float((h >> 16) & 0xffff) + float((h >> 32) & 0xffff) + float(h >> 48);
  return (sum / 65536.0f - 2.0f) * 1.7320508f;
}

class HeadRenderer {
 public:
  HeadRenderer(const SynthScene& scene, const SynthOptions& options, const RigDefinition& rig)
      : scene_(scene), options_(options), rig_(rig), crownY_(scene.bodyBounds().max.y()) {}

  float albedoAt(const SurfaceHit& hit) const {
    if (hit.kind == SurfaceKind::Platform) return float(options_.platformAlbedo);
    const float y = hit.point.y();
    if (y > crownY_ - float(options_.hairDepthMm)) return float(options_.hairAlbedo);
    if (options_.darkBand && y > 0.46f * crownY_ && y < 0.54f * crownY_ && std::abs(hit.point.x()) < 0.13f * crownY_)
      return float(options_.darkBandAlbedo);
    return float(options_.skinAlbedo);
  }

  void lightsAt(const SurfaceHit& hit, const std::vector<GroupProjector>& projectors, std::vector<Light>& out) const {
    const Eigen::Vector3f origin = hit.point + kShadowRayOffsetMm * hit.geometricNormal;
    for (std::uint32_t p = 0; p < projectors.size(); ++p) {
      const Eigen::Vector3f centre = projectors[p].worldFromProjector.translation.cast<float>();
      const Eigen::Vector3f toProjector = centre - hit.point;
      const float distance = toProjector.norm();
      const float cosine = hit.normal.dot(toProjector) / distance;
      if (cosine <= 0 || hit.geometricNormal.dot(toProjector) <= 0) continue;
      const auto pixel = projectors[p].model.project(projectors[p].worldFromProjector.applyInverse(hit.point.cast<double>()));
      if (!pixel || !projectors[p].model.contains(*pixel)) continue;
      if (scene_.occluded(origin, centre)) continue;
      const float falloff = float(kReferenceDistanceMm) / distance;
      out.push_back({float(pixel->x()), cosine * falloff * falloff, p});
    }
  }

  HeadView view(const Head& head, const std::vector<GroupProjector>& projectors, SynthHeadReport& report) const {
    const CameraModel& camera = head.camera.model;
    const int width = camera.width, height = camera.height;
    std::vector<float> albedo(std::size_t(width) * height, 0.f);
    std::vector<std::vector<Light>> rowLights(height);
    std::vector<std::vector<std::uint8_t>> rowCounts(height);
    std::atomic<std::size_t> bodyPixels{0}, litPixels{0}, platformPixels{0};
    const Eigen::Vector3f origin = head.worldFromCamera.translation.cast<float>();
    parallelFor(std::size_t(height), options_.threads, [&](std::size_t y) -> Status {
      std::size_t body = 0, lit = 0, platform = 0;
      auto& counts = rowCounts[y];
      counts.assign(width, 0);
      for (int x = 0; x < width; ++x) {
        const Eigen::Vector3d local = camera.rayDirection({double(x), double(y)});
        const Eigen::Vector3f direction = (head.worldFromCamera.rotation * local).cast<float>();
        const auto hit = scene_.intersect(origin, direction);
        if (!hit) continue;
        albedo[y * width + x] = albedoAt(*hit);
        const std::size_t before = rowLights[y].size();
        lightsAt(*hit, projectors, rowLights[y]);
        counts[x] = std::uint8_t(rowLights[y].size() - before);
        if (hit->kind == SurfaceKind::Body) {
          ++body;
          lit += counts[x] > 0;
        } else {
          ++platform;
        }
      }
      bodyPixels += body;
      litPixels += lit;
      platformPixels += platform;
      return {};
    });
    report.bodyPixels = bodyPixels;
    report.litBodyPixels = litPixels;
    report.platformPixels = platformPixels;

    HeadView out;
    out.albedo = std::move(albedo);
    out.first.reserve(out.albedo.size() + 1);
    out.first.push_back(0);
    for (int y = 0; y < height; ++y) {
      out.lights.insert(out.lights.end(), rowLights[y].begin(), rowLights[y].end());
      for (int x = 0; x < width; ++x) out.first.push_back(out.first.back() + rowCounts[y][x]);
    }
    return out;
  }

  GrayImage frame(const Head& head, std::size_t headIndex, const HeadView& view, const PatternFrame& pattern,
                  std::size_t frameIndex, const std::vector<GroupProjector>& projectors) const {
    const CameraModel& camera = head.camera.model;
    GrayImage image(camera.width, camera.height);
    const float scale = float(255.0 * options_.gain * head.camera.exposureUs / kReferenceExposureUs);
    const float ambient = float(options_.ambient);
    const float readVariance = float(options_.readNoise * options_.readNoise);
    const float shotScale = float(options_.levelsPerElectronSqrt * options_.levelsPerElectronSqrt);
    const bool noisy = options_.readNoise > 0;
    const std::uint64_t frameKey = splitmix64(options_.seed ^ splitmix64((std::uint64_t(headIndex) << 32) | frameIndex));
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
      float projected = 0;
      for (std::uint32_t l = view.first[i]; l < view.first[i + 1]; ++l) {
        const Light& light = view.lights[l];
        projected += light.irradiance *
                     float(rig_.patterns.intensity(pattern, light.u, projectors[light.projector].model.width));
      }
      float value = scale * view.albedo[i] * (ambient + projected);
      if (noisy) value += std::sqrt(readVariance + shotScale * value) * gaussianFromHash(splitmix64(frameKey + i));
      image.pixels[i] = std::uint8_t(std::clamp(std::lround(value), 0l, 255l));
    }
    return image;
  }

 private:
  const SynthScene& scene_;
  const SynthOptions& options_;
  const RigDefinition& rig_;
  float crownY_;
};

}  // namespace

Result<SynthReport> ScanSynthesiser::render(const RigDefinition& rig, RecordingWriter& writer) const {
  return render(rig, [&](const RecordingWriter::FrameInfo& info, GrayImage&& image) { return writer.addFrame(info, image); });
}

Result<SynthReport> ScanSynthesiser::render(const RigDefinition& rig, const FrameSink& sink) const {
  for (const auto& id : options_.droppedHeads) {
    if (rig.findHead(id) == nullptr) return fail(ErrorCode::InvalidInput, "cannot drop head '" + id + "': rig " + rig.name + " has no such head");
  }
  const AxisAlignedBox& bounds = scene_.bodyBounds();
  const double reach = std::max({std::abs(bounds.min.x()), std::abs(bounds.max.x()), std::abs(bounds.min.z()), std::abs(bounds.max.z())});
  if (bounds.min.y() < -1 || bounds.max.y() > rig.volume.heightMm || reach > rig.volume.radiusMm)
    return fail(ErrorCode::InvalidInput, "the body does not fit rig " + rig.name + "'s scan volume (" +
                                             std::to_string(int(rig.volume.radiusMm)) + " mm radius, " +
                                             std::to_string(int(rig.volume.heightMm)) + " mm tall, standing on Y = 0)");
  const HeadRenderer renderer(scene_, options_, rig);
  const auto patterns = rig.patterns.frames();
  SynthReport report;
  double groupStartSeconds = 0;
  for (std::size_t g = 0; g < rig.schedule.size(); ++g) {
    std::vector<const Head*> active;
    std::vector<GroupProjector> projectors;
    for (const auto& id : rig.schedule[g]) {
      if (options_.droppedHeads.contains(id)) continue;
      const Head* head = rig.findHead(id);
      active.push_back(head);
      projectors.push_back({head->worldFromProjector(), head->projector.model});
    }
    const double framePeriod = rig.groupDurationSeconds(g) / double(patterns.size());
    for (const Head* head : active) {
      const std::size_t headIndex = std::size_t(head - rig.heads.data());
      SynthHeadReport& headReport = report.heads.emplace_back();
      headReport.headId = head->id;
      const HeadView view = renderer.view(*head, projectors, headReport);
      auto ok = parallelFor(patterns.size(), options_.threads, [&](std::size_t f) -> Status {
        GrayImage image = renderer.frame(*head, headIndex, view, patterns[f], f, projectors);
        const auto timestamp = std::int64_t(std::llround((groupStartSeconds + double(f) * framePeriod) * 1e6));
        return sink({head->id, f, head->camera.exposureUs, timestamp}, std::move(image));
      });
      if (!ok) return fail(ok.error());
      report.frames += patterns.size();
    }
    groupStartSeconds += rig.groupDurationSeconds(g);
  }
  return report;
}

}  // namespace scanstation
