#include "scanstation/garment/penetration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>

#include "scanstation/common/parallel.hpp"

namespace scanstation::garment {


namespace {

constexpr int throughPasses = 3;  // the layer's vertices poking through, pushed out this many times over
// A layer vertex outside the garment but farther than this from it is not poking through: it is
// beyond the garment's reach (a hand below a sleeve's end that the covered mask let in).
constexpr float maxPokeMm = 30;
// How far beyond maxPokeMm a through-pass measures, so that the next can look at fewer vertices.
constexpr float reachSlackMm = 10;
constexpr float maxEdgeStepSigmas = 4;
// The garment's vertices are searched for their closest points on the layer in runs of this
// many, in their order: neighbours along a ring, each search bounded by the one before.
constexpr std::size_t searchRun = 32;
constexpr int creasePasses = 8;

Eigen::Vector3f faceNormal(const TriangleMesh& mesh, std::uint32_t triangle) {
  const auto& t = mesh.triangles[triangle];
  const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
  return n.norm() > 0 ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::Zero();
}

// Where p is against a surface, at its closest point: the signed distance (positive outside)
// along the face's normal. Unknown where p lies off the surface's edge rather than in front of
// or behind it -- beyond an open layer's waistband, say -- where the normal says nothing.
struct Side {
  float distance = 0;
  Eigen::Vector3f normal{0, 0, 0};
  Eigen::Vector3f point{0, 0, 0};
  std::uint32_t triangle = 0;
};
std::optional<Side> sideOf(const TriangleMesh& mesh, const ClosestPoint& c, const Eigen::Vector3f& p) {
  if (c.triangle == ClosestPoint::kNoTriangle) return std::nullopt;
  const Eigen::Vector3f n = faceNormal(mesh, c.triangle);
  const Eigen::Vector3f offset = p - c.point;
  const float along = offset.dot(n);
  if (offset.norm() > 1e-4f && std::abs(along) < 0.5f * offset.norm()) return std::nullopt;
  return Side{along, n, c.point, c.triangle};
}

// Whether points lie inside a garment: the garment closed over its openings, which are level
// rings (neckline, hem, sleeve ends) that a level ray never passes through. A ray in the section
// plane crosses the garment's section an odd number of times from inside; three rays vote, so
// a ray grazing a vertex does not decide.
class GarmentVolume {
 public:
  explicit GarmentVolume(const TriangleMesh& mesh) : mesh_(mesh) {
    const AxisAlignedBox box = mesh.bounds();
    bottom_ = box.min.y();
    bins_.resize(std::size_t((box.max.y() - bottom_) / binMm) + 1);
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const auto [lo, hi] = std::minmax({mesh.vertices[tri[0]].y(), mesh.vertices[tri[1]].y(), mesh.vertices[tri[2]].y()});
      for (std::size_t b = bin(lo); b <= bin(hi); ++b) bins_[b].push_back(t);
    }
  }

  bool contains(const Eigen::Vector3f& p) const {
    if (p.y() < bottom_ || bin(p.y()) >= bins_.size()) return false;
    int odd = 0;
    for (const Eigen::Vector2f& direction : {Eigen::Vector2f(1, 0), Eigen::Vector2f(-0.6f, 0.8f), Eigen::Vector2f(-0.6f, -0.8f)})
      odd += crossings(p, direction) % 2;
    return odd >= 2;
  }

 private:
  static constexpr float binMm = 5;
  std::size_t bin(float y) const { return std::size_t(std::max(0.0f, (y - bottom_) / binMm)); }

  // How often the ray from p along `direction` (in x, z) crosses the garment's section at p's height.
  int crossings(const Eigen::Vector3f& p, const Eigen::Vector2f& direction) const {
    int count = 0;
    const Eigen::Vector2f origin(p.x(), p.z());
    for (std::uint32_t t : bins_[bin(p.y())]) {
      // The triangle's section at height p.y: the segment between its two edges that cross it.
      std::array<Eigen::Vector2f, 2> ends;
      int found = 0;
      const auto& tri = mesh_.triangles[t];
      for (int k = 0; k < 3 && found < 2; ++k) {
        const Eigen::Vector3f &a = mesh_.vertices[tri[std::size_t(k)]], &b = mesh_.vertices[tri[std::size_t((k + 1) % 3)]];
        if ((a.y() > p.y()) == (b.y() > p.y())) continue;
        const float s = (p.y() - a.y()) / (b.y() - a.y());
        const Eigen::Vector3f q = a + s * (b - a);
        ends[std::size_t(found++)] = {q.x(), q.z()};
      }
      if (found < 2) continue;
      // Does the ray cross segment ends[0]..ends[1]?
      const Eigen::Vector2f e = ends[1] - ends[0], w = ends[0] - origin;
      const float denom = direction.x() * e.y() - direction.y() * e.x();
      if (std::abs(denom) < 1e-9f) continue;
      const float along = (w.x() * e.y() - w.y() * e.x()) / denom;  // on the ray
      const float at = (w.x() * direction.y() - w.y() * direction.x()) / denom;  // on the segment
      if (along > 0 && at >= 0 && at < 1) ++count;
    }
    return count;
  }

  const TriangleMesh& mesh_;
  float bottom_ = 0;
  std::vector<std::vector<std::uint32_t>> bins_;
};

// As sideOf, but where the closest point c is on an edge or corner of the layer, so that its
// face's normal does not say the side, the layer's volume does; the way out is then straight away
// from the closest point (or, from inside, the face's normal).
std::optional<Side> sideOfLayer(const TriangleMesh& mesh, const ClosestPoint& c, const GarmentVolume& volume, const Eigen::Vector3f& p) {
  if (auto side = sideOf(mesh, c, p)) return side;
  if (c.triangle == ClosestPoint::kNoTriangle || c.distance <= 0) return std::nullopt;
  const bool inside = volume.contains(p);
  const Eigen::Vector3f away = (p - c.point) / c.distance;
  return Side{inside ? -c.distance : c.distance, inside ? faceNormal(mesh, c.triangle) : away, c.point, c.triangle};
}

// Closest points of a run of nearby points, in turn. The nearest point of the mesh to p is no
// farther than the last point's nearest plus the step from there to p, so each search is bounded
// by that: from a loose garment's hem, say, far from the legs, an unbounded search of a scan's
// BVH visits much of it before the sphere shrinks.
// Searches farther than `within` find nothing (kNoTriangle).
class NearestAlongARun {
 public:
  explicit NearestAlongARun(const MeshDistanceQuery& query, float within = std::numeric_limits<float>::infinity())
      : query_(query), within_(within) {}

  ClosestPoint operator()(const Eigen::Vector3f& p) {
    const float bound = std::isfinite(lastDistance_) ? (lastDistance_ + (p - last_).norm()) * (1 + 1e-5f) + 1e-3f : within_;
    ClosestPoint c = query_.closest(p, std::min(bound, within_));
    // Nothing within the last one's bound is only rounding, as nothing within `within` is not.
    if (c.triangle == ClosestPoint::kNoTriangle && bound < within_) c = query_.closest(p, within_);
    last_ = p;
    lastDistance_ = c.distance;  // infinite where nothing was found: the next search is bounded by `within` alone
    return c;
  }

 private:
  const MeshDistanceQuery& query_;
  float within_;
  Eigen::Vector3f last_{0, 0, 0};
  float lastDistance_ = std::numeric_limits<float>::infinity();
};

// visit(i, p, c) for each i in [0, count): p = pointOf(i), c its closest point on `query`'s mesh
// within `within`. The points are searched in runs of searchRun, in order (NearestAlongARun), and
// the runs are spread over the threads.
template <class PointOf, class Visit>
void searchInRuns(std::size_t count, unsigned threads, const MeshDistanceQuery& query, float within, const PointOf& pointOf,
                  const Visit& visit) {
  (void)parallelFor((count + searchRun - 1) / searchRun, threads, [&](std::size_t run) -> Status {
    NearestAlongARun nearest(query, within);
    for (std::size_t i = run * searchRun; i < std::min(count, (run + 1) * searchRun); ++i) {
      const Eigen::Vector3f p = pointOf(i);
      visit(i, p, nearest(p));
    }
    return {};
  });
}

}  // namespace

std::vector<std::uint8_t> edgeVertices(const TriangleMesh& mesh) {
  // Each undirected edge as one sorted key; an edge that appears once is on an opening.
  std::vector<std::uint64_t> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
      edges.push_back(std::uint64_t(std::min(a, b)) << 32 | std::max(a, b));
    }
  std::ranges::sort(edges);
  std::vector<std::uint8_t> edge(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) edge[edges[i] >> 32] = edge[edges[i] & 0xffffffffu] = 1;
    i = j;
  }
  return edge;
}

std::vector<std::uint8_t> insideVolume(const TriangleMesh& mesh, const std::vector<Eigen::Vector3f>& points) {
  const GarmentVolume volume(mesh);
  std::vector<std::uint8_t> inside(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) inside[i] = volume.contains(points[i]);
  return inside;
}

Result<PenetrationReport> resolvePenetration(TriangleMesh& garment, const Layer& under, float sigma, unsigned threads) {
  if (!under.mesh || !under.distance) return fail(ErrorCode::InvalidInput, "penetration: no layer to keep the garment outside of");
  if (!under.covered.empty() && under.covered.size() != under.mesh->vertices.size())
    return fail(ErrorCode::InvalidInput, "penetration: the covered-vertex mask does not match the layer");
  if (!(sigma >= 0)) return fail(ErrorCode::InvalidInput, "penetration: the tolerance sigma must be zero or more");
  if (Status valid = garment.validate(); !valid) return fail(valid.error());
  const std::vector<std::uint8_t> edge = edgeVertices(garment);
  PenetrationReport report;

  // Eq. 6-21: to sigma outside, across only for an edge vertex.
  auto moveTo = [&](std::uint32_t v, Eigen::Vector3f target) {
    if (edge[v]) target.y() = garment.vertices[v].y();
    garment.vertices[v] = target;
  };
  // An edge vertex moves across only: as far along the normal's level part as brings it sigma
  // out along the normal itself (at most a few sigma, where the normal is nearly vertical).
  auto moveEdgeOut = [&](std::uint32_t v, const Side& side) {
    Eigen::Vector3f level(side.normal.x(), 0, side.normal.z());
    const float across = level.norm();
    if (across < 1e-3f) return;
    level /= across;
    const float needed = sigma - (garment.vertices[v] - side.point).dot(side.normal);
    garment.vertices[v] += std::min(needed / (across * across), maxEdgeStepSigmas * sigma) * level;
  };
  std::vector<float> depth(garment.vertices.size(), 0);
  const GarmentVolume underVolume(*under.mesh);
  // In a crease (an armpit) a vertex moved out from one side may come near the other: those moved
  // are looked at again, a few times.
  std::vector<std::uint8_t> movedNow(garment.vertices.size(), 0), everMoved(garment.vertices.size(), 0);
  const auto pushVerticesOut = [&](std::vector<std::uint32_t> active) {
    for (int pass = 0; pass < creasePasses && !active.empty(); ++pass) {
      searchInRuns(active.size(), threads, *under.distance, std::numeric_limits<float>::infinity(),
                   [&](std::size_t i) { return garment.vertices[active[i]]; },
                   [&](std::size_t i, const Eigen::Vector3f& p, const ClosestPoint& c) {
                     const std::uint32_t v = active[i];
                     movedNow[v] = 0;
                     const auto side = sideOfLayer(*under.mesh, c, underVolume, p);
                     if (!side || side->distance >= sigma - 1e-3f) return;
                     depth[v] = std::max(depth[v], -side->distance);
                     // Out by what it lacks, from where it is: not onto the closest point, which vertices
                     // near a corner of the layer share, and which would fold them onto one point.
                     if (edge[v]) moveEdgeOut(v, *side);
                     else moveTo(v, p + (sigma - side->distance) * side->normal);
                     movedNow[v] = everMoved[v] = 1;
                   });
      std::erase_if(active, [&](std::uint32_t v) { return !movedNow[v]; });
    }
  };
  std::vector<std::uint32_t> all(garment.vertices.size());
  std::iota(all.begin(), all.end(), 0u);
  pushVerticesOut(std::move(all));

  // The layer's vertices outside the garment (poking through it) push its nearest triangle out.
  // A pass moves no point of the garment farther than its largest push, so a layer vertex farther
  // than maxPokeMm plus that push from the garment before it cannot reach it in the next pass:
  // each pass measures out to maxPokeMm + reachSlackMm, and the next looks only at the vertices
  // within maxPokeMm + its push, or at all of them again after a push beyond the slack.
  const AxisAlignedBox span = garment.bounds();
  std::vector<std::uint32_t> inSpan;
  for (std::uint32_t i = 0; i < under.mesh->vertices.size(); ++i) {
    const float y = under.mesh->vertices[i].y();
    if (y >= span.min.y() && y <= span.max.y() && (under.covered.empty() || under.covered[i])) inSpan.push_back(i);
  }
  std::vector<std::uint32_t> withinReach = inSpan;
  std::mutex merge;
  std::vector<std::uint32_t> pushed;
  for (int pass = 0; pass < throughPasses; ++pass) {
    const GarmentVolume volume(garment);
    auto query = MeshDistanceQuery::create(garment);
    if (!query) return fail(query.error());
    std::vector<float> distance(withinReach.size(), std::numeric_limits<float>::infinity());
    std::vector<std::pair<std::uint32_t, Eigen::Vector3f>> pushes;
    searchInRuns(withinReach.size(), threads, *query, maxPokeMm + reachSlackMm,
                 [&](std::size_t i) { return under.mesh->vertices[withinReach[i]]; },
                 [&](std::size_t i, const Eigen::Vector3f& p, const ClosestPoint& c) {
                   if (c.triangle == ClosestPoint::kNoTriangle) return;
                   distance[i] = c.distance;
                   if (c.distance > maxPokeMm) return;
                   const Eigen::Vector3f n = faceNormal(garment, c.triangle);
                   // Well inside the nearest triangle is inside the garment; only the rest need the volume's vote.
                   if ((p - c.point).dot(n) <= -sigma || volume.contains(p)) return;
                   const Eigen::Vector3f by = (std::max(0.0f, (p - c.point).dot(n)) + sigma) * n;
                   std::lock_guard lock(merge);
                   for (std::uint32_t v : garment.triangles[c.triangle]) pushes.emplace_back(v, by);
                 });
    if (pushes.empty()) break;
    report.layerVerticesThrough += pushes.size() / 3;
    // Each garment vertex moves by the largest push it was given.
    std::vector<Eigen::Vector3f> largest(garment.vertices.size(), Eigen::Vector3f::Zero());
    for (const auto& [v, by] : pushes)
      if (by.squaredNorm() > largest[v].squaredNorm()) largest[v] = by;
    float farthest = 0;
    for (std::uint32_t v = 0; v < garment.vertices.size(); ++v)
      if (largest[v].squaredNorm() > 0) {
        moveTo(v, garment.vertices[v] + largest[v]);
        pushed.push_back(v);
        farthest = std::max(farthest, largest[v].norm());
      }
    if (farthest > reachSlackMm) {
      withinReach = inSpan;
      continue;
    }
    std::size_t kept = 0;
    for (std::size_t i = 0; i < withinReach.size(); ++i)
      if (distance[i] <= maxPokeMm + farthest) withinReach[kept++] = withinReach[i];
    withinReach.resize(kept);
  }
  // A push out from one side of a crease may bring the garment near the other.
  std::ranges::sort(pushed);
  pushed.erase(std::unique(pushed.begin(), pushed.end()), pushed.end());
  pushVerticesOut(std::move(pushed));
  report.garmentVerticesMoved = std::size_t(std::ranges::count(everMoved, std::uint8_t(1)));
  report.deepestMm = depth.empty() ? 0 : *std::ranges::max_element(depth);
  return report;
}

}  // namespace scanstation::garment
