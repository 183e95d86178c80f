#include "scanstation/mesh/mesh_distance.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace scanstation {
namespace {

// Below this squared sine of the angle at corner a, a triangle counts as degenerate and is
// measured as its three edges: it is then at most 1e-5 of its edge length thick, so the
// edges are as near as float arithmetic can tell, and the plane normal would be noise.
constexpr float kDegenerateSine2 = 1e-10f;

// Coordinates beyond this (1000 km) would overflow the float products of the region tests
// (they grow with the fourth power of the size); Embree also ignores boxes beyond ~1.8e19.
constexpr float kMaxCoordinateMm = 1e9f;

// What the callback reads of one triangle, side by side in one record (a cache line or two
// per candidate instead of three scattered vertex reads).
struct Candidate {
  Eigen::Vector3f a, b, c;
  Eigen::Vector3f unitNormal;  // zero for a degenerate triangle
};

Eigen::Vector3f closestPointOnSegment(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3f ab = b - a;
  const float length2 = ab.squaredNorm();
  if (!(length2 > 0)) return a;  // a point (or underflow): a is as good as any
  const float t = (p - a).dot(ab) / length2;
  // Written so that a NaN (from overflow) lands on a rather than propagating.
  return a + (t > 0 ? (t < 1 ? t : 1.f) : 0.f) * ab;
}

// The nearest of the three edges: for a triangle that has collapsed to a segment or a point.
Eigen::Vector3f closestPointOnEdges(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                    const Eigen::Vector3f& c) {
  const std::array<Eigen::Vector3f, 3> candidates{closestPointOnSegment(p, a, b), closestPointOnSegment(p, b, c),
                                                  closestPointOnSegment(p, c, a)};
  std::size_t best = 0;
  float best2 = (candidates[0] - p).squaredNorm();
  for (std::size_t i = 1; i < candidates.size(); ++i) {
    const float d2 = (candidates[i] - p).squaredNorm();
    if (d2 < best2) {
      best2 = d2;
      best = i;
    }
  }
  return candidates[best];
}

}  // namespace

Eigen::Vector3f closestPointOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                       const Eigen::Vector3f& c) {
  // The plane of the triangle is split into seven Voronoi regions: three of the corners,
  // three of the edges and the face. Each test below uses only dot products of the edges
  // with the vectors from the corners to p; every division is by a quantity that is zero
  // only for a degenerate triangle, which falls through to the edge-wise measurement.
  const Eigen::Vector3f ab = b - a;
  const Eigen::Vector3f ac = c - a;

  // Corner a: p lies behind a along both edges leaving a.
  const Eigen::Vector3f ap = p - a;
  const float d1 = ab.dot(ap);
  const float d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;

  // Corner b.
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp);
  const float d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;

  // Edge ab: between a and b along ab, and on the far side of ab from c (vc, the barycentric
  // weight of c times twice the squared area, is not positive).
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const float denominator = d1 - d3;  // = |ab|^2
    if (denominator > 0) return a + (d1 / denominator) * ab;
    return closestPointOnEdges(p, a, b, c);
  }

  // Corner c.
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp);
  const float d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;

  // Edge ac.
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const float denominator = d2 - d6;  // = |ac|^2
    if (denominator > 0) return a + (d2 / denominator) * ac;
    return closestPointOnEdges(p, a, b, c);
  }

  // Edge bc.
  const float va = d3 * d6 - d5 * d4;
  const float alongB = d4 - d3;  // = (c - b) . (p - b)
  const float alongC = d5 - d6;  // = (b - c) . (p - c)
  if (va <= 0 && alongB >= 0 && alongC >= 0) {
    const float denominator = alongB + alongC;  // = |bc|^2
    if (denominator > 0) return b + (alongB / denominator) * (c - b);
    return closestPointOnEdges(p, a, b, c);
  }

  // The face: p projects inside the triangle; drop it onto the plane. The normal is taken
  // from the cross product (not from va + vb + vc, which cancels badly for thin triangles).
  const Eigen::Vector3f normal = ab.cross(ac);
  const float normal2 = normal.squaredNorm();
  if (!(normal2 > kDegenerateSine2 * ab.squaredNorm() * ac.squaredNorm())) return closestPointOnEdges(p, a, b, c);
  return p - (normal.dot(ap) / normal2) * normal;
}

struct MeshDistanceQuery::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Candidate> candidates;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

namespace {

// The distance to a triangle's plane is a lower bound on the distance to the triangle; a
// candidate whose plane is farther than the best so far by more than this relative margin
// is skipped without the exact test. The margin covers the bound's own rounding (a few float
// epsilons of |p - a|) for triangles up to ~50 times larger than the distance; for a point
// nearer than that to a large triangle the answer can be too far by at most a few float
// epsilons of the triangle's size, below the resolution of the coordinates themselves.
constexpr float kPlaneCullMargin = 1e-5f;

// What one query carries through Embree's traversal: its own, on the caller's stack, so that
// concurrent queries share nothing but the read-only scene.
struct QueryState {
  const Candidate* candidates = nullptr;
  Eigen::Vector3f p{0, 0, 0};
  Eigen::Vector3f point{0, 0, 0};
  float best2 = 0;
  std::uint32_t triangle = ClosestPoint::kNoTriangle;
};

// The box of one triangle, for Embree's BVH builder.
void triangleBounds(const RTCBoundsFunctionArguments* args) {
  const Candidate& t = static_cast<const Candidate*>(args->geometryUserPtr)[args->primID];
  const Eigen::Vector3f lo = t.a.cwiseMin(t.b).cwiseMin(t.c);
  const Eigen::Vector3f hi = t.a.cwiseMax(t.b).cwiseMax(t.c);
  RTCBounds* box = args->bounds_o;
  box->lower_x = lo.x();
  box->lower_y = lo.y();
  box->lower_z = lo.z();
  box->upper_x = hi.x();
  box->upper_y = hi.y();
  box->upper_z = hi.z();
}

// Called by rtcPointQuery for every triangle whose box meets the query sphere: measures it
// exactly and, when it is nearer than the best so far, shrinks the sphere to it so that
// traversal culls everything farther.
bool pointQueryCallback(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<QueryState*>(args->userPtr);
  const Candidate& t = state->candidates[args->primID];
  const float best = args->query->radius;  // = sqrt(best2), or infinity before the first
  if (std::abs(t.unitNormal.dot(state->p - t.a)) > best * (1 + kPlaneCullMargin)) return false;
  const Eigen::Vector3f q = closestPointOnTriangle(state->p, t.a, t.b, t.c);
  const float d2 = (q - state->p).squaredNorm();
  if (!(d2 < state->best2)) return false;
  state->best2 = d2;
  state->point = q;
  state->triangle = args->primID;
  // sqrt is monotonic and correctly rounded, so this never grows the radius.
  args->query->radius = std::sqrt(d2);
  return true;
}

}  // namespace

MeshDistanceQuery::MeshDistanceQuery(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MeshDistanceQuery::MeshDistanceQuery(MeshDistanceQuery&&) noexcept = default;
MeshDistanceQuery& MeshDistanceQuery::operator=(MeshDistanceQuery&&) noexcept = default;
MeshDistanceQuery::~MeshDistanceQuery() = default;

Result<MeshDistanceQuery> MeshDistanceQuery::create(const TriangleMesh& mesh) {
  if (mesh.empty()) return fail(ErrorCode::InvalidInput, "mesh distance: the mesh has no triangles");
  if (auto ok = mesh.validate(); !ok) return fail(ok.error().context("mesh distance"));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (mesh.vertices[i].cwiseAbs().maxCoeff() > kMaxCoordinateMm)
      return fail(ErrorCode::InvalidInput,
                  "mesh distance: vertex " + std::to_string(i) + " has a coordinate beyond 1e9 mm");
  }
  if (mesh.triangles.size() >= std::numeric_limits<std::uint32_t>::max())  // kNoTriangle stays free
    return fail(ErrorCode::InvalidInput, "mesh distance: more triangles than Embree can index");

  auto impl = std::make_unique<Impl>();
  impl->candidates.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    Candidate candidate{mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], Eigen::Vector3f::Zero()};
    const Eigen::Vector3f normal = (candidate.b - candidate.a).cross(candidate.c - candidate.a);
    const float length = normal.norm();
    if (length > 0 && std::isfinite(length)) candidate.unitNormal = normal / length;
    impl->candidates.push_back(candidate);
  }

  impl->device = rtcNewDevice(nullptr);
  if (impl->device == nullptr) return fail(ErrorCode::Device, "mesh distance: Embree cannot create a device");
  impl->scene = rtcNewScene(impl->device);
  // A user geometry: Embree keeps only the boxes (one triangle each), the callback measures.
  // The triangles themselves stay in `candidates`, so none is lost to Embree's own filtering.
  RTCGeometry geometry = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geometry, static_cast<unsigned>(mesh.triangles.size()));
  rtcSetGeometryUserData(geometry, impl->candidates.data());  // never reallocated
  rtcSetGeometryBoundsFunction(geometry, triangleBounds, nullptr);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl->scene);
  if (rtcGetDeviceError(impl->device) != RTC_ERROR_NONE)
    return fail(ErrorCode::Device, "mesh distance: Embree failed to build the BVH");
  return MeshDistanceQuery(std::move(impl));
}

ClosestPoint MeshDistanceQuery::closest(const Eigen::Vector3f& p) const {
  // Every triangle has a box in the BVH and the search starts unbounded, so one is found.
  return closest(p, std::numeric_limits<float>::infinity());
}

ClosestPoint MeshDistanceQuery::closest(const Eigen::Vector3f& p, float withinMm) const {
  if (!p.allFinite() || std::isnan(withinMm)) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    return ClosestPoint{Eigen::Vector3f::Constant(nan), ClosestPoint::kNoTriangle, nan};
  }
  QueryState state;
  state.candidates = impl_->candidates.data();
  state.p = p;
  withinMm = std::max(withinMm, 0.0f);  // a negative bound finds nothing, like a zero one
  state.best2 = withinMm * withinMm;

  RTCPointQuery query;
  query.x = p.x();
  query.y = p.y();
  query.z = p.z();
  query.time = 0;
  query.radius = withinMm;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, pointQueryCallback, &state);
  if (state.triangle == ClosestPoint::kNoTriangle)
    return ClosestPoint{Eigen::Vector3f::Zero(), ClosestPoint::kNoTriangle, std::numeric_limits<float>::infinity()};
  return ClosestPoint{state.point, state.triangle, std::sqrt(state.best2)};
}

float MeshDistanceQuery::distance(const Eigen::Vector3f& p) const { return closest(p).distance; }

}  // namespace scanstation
