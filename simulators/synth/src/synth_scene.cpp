#include "scanstation/simulators/synth_scene.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

namespace scanstation {
namespace {

constexpr int kPlatformSegments = 96;

}  // namespace

struct SynthScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  unsigned bodyGeometry = 0;
  TriangleMesh body;
  std::vector<Eigen::Vector3f> normals;
  AxisAlignedBox bounds;

  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  unsigned attachMesh(const std::vector<Eigen::Vector3f>& vertices, const std::vector<std::array<std::uint32_t, 3>>& triangles) {
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), vertices.size()));
    for (std::size_t i = 0; i < vertices.size(); ++i) std::memcpy(vb + 3 * i, vertices[i].data(), 3 * sizeof(float));
    auto* ib = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(std::uint32_t), triangles.size()));
    std::memcpy(ib, triangles.data(), triangles.size() * 3 * sizeof(std::uint32_t));
    rtcCommitGeometry(geometry);
    const unsigned id = rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    return id;
  }
};

SynthScene::SynthScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SynthScene::SynthScene(SynthScene&&) noexcept = default;
SynthScene& SynthScene::operator=(SynthScene&&) noexcept = default;
SynthScene::~SynthScene() = default;

Result<SynthScene> SynthScene::create(const TriangleMesh& body, float platformRadiusMm) {
  if (body.empty()) return fail(ErrorCode::InvalidInput, "the body mesh has no triangles");
  if (auto ok = body.validate(); !ok) return fail(ok.error().context("body mesh"));
  auto impl = std::make_unique<Impl>();
  impl->device = rtcNewDevice(nullptr);
  if (impl->device == nullptr) return fail(ErrorCode::Device, "Embree: cannot create a device");
  impl->scene = rtcNewScene(impl->device);
  impl->body = body;
  impl->normals = body.vertexNormals();
  impl->bounds = body.bounds();
  impl->bodyGeometry = impl->attachMesh(body.vertices, body.triangles);

  std::vector<Eigen::Vector3f> disc{Eigen::Vector3f::Zero()};
  std::vector<std::array<std::uint32_t, 3>> fan;
  for (int i = 0; i < kPlatformSegments; ++i) {
    const double a = 2 * std::numbers::pi * i / kPlatformSegments;
    disc.emplace_back(platformRadiusMm * float(std::cos(a)), 0.f, platformRadiusMm * float(std::sin(a)));
    fan.push_back({0u, std::uint32_t(1 + (i + 1) % kPlatformSegments), std::uint32_t(1 + i)});
  }
  impl->attachMesh(disc, fan);
  rtcCommitScene(impl->scene);
  if (rtcGetDeviceError(impl->device) != RTC_ERROR_NONE) return fail(ErrorCode::Device, "Embree: building the scene failed");
  return SynthScene(std::move(impl));
}

std::optional<SurfaceHit> SynthScene::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = origin.x();
  rh.ray.org_y = origin.y();
  rh.ray.org_z = origin.z();
  rh.ray.dir_x = direction.x();
  rh.ray.dir_y = direction.y();
  rh.ray.dir_z = direction.z();
  rh.ray.tnear = 0;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xffffffffu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;

  SurfaceHit hit;
  hit.distance = rh.ray.tfar;
  hit.point = origin + rh.ray.tfar * direction;
  Eigen::Vector3f ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  ng.normalize();
  if (ng.dot(direction) > 0) ng = -ng;
  hit.geometricNormal = ng;
  if (rh.hit.geomID == impl_->bodyGeometry) {
    hit.kind = SurfaceKind::Body;
    const auto& t = impl_->body.triangles[rh.hit.primID];
    const float u = rh.hit.u, v = rh.hit.v;
    Eigen::Vector3f n = (1 - u - v) * impl_->normals[t[0]] + u * impl_->normals[t[1]] + v * impl_->normals[t[2]];
    if (n.squaredNorm() < 1e-12f) n = ng;
    n.normalize();
    hit.normal = n.dot(direction) > 0 ? Eigen::Vector3f(-n) : n;
  } else {
    hit.kind = SurfaceKind::Platform;
    hit.normal = ng;
  }
  return hit;
}

bool SynthScene::occluded(const Eigen::Vector3f& from, const Eigen::Vector3f& to) const {
  const Eigen::Vector3f d = to - from;
  const float length = d.norm();
  if (length <= 0) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray{};
  ray.org_x = from.x();
  ray.org_y = from.y();
  ray.org_z = from.z();
  ray.dir_x = d.x() / length;
  ray.dir_y = d.y() / length;
  ray.dir_z = d.z() / length;
  ray.tnear = 0;
  ray.tfar = length;
  ray.mask = 0xffffffffu;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0;  // Embree sets tfar to -inf on a hit
}

const AxisAlignedBox& SynthScene::bodyBounds() const { return impl_->bounds; }

}  // namespace scanstation
