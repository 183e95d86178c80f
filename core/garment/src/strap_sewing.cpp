#include "strap_sewing.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <optional>

namespace scanstation::garment {

using body::Point2;
using Eigen::Vector3f;

namespace {

constexpr float strapRowMm = 25;     // between a strap's rows, along it over the shoulder
constexpr float strapColumnMm = 15;  // between its planes, across it

using Polyline3 = std::vector<Vector3f>;

Polyline3 resampled(const Polyline3& line, std::size_t count) {
  std::vector<float> at{0};
  for (std::size_t i = 1; i < line.size(); ++i) at.push_back(at.back() + (line[i] - line[i - 1]).norm());
  Polyline3 out;
  std::size_t k = 1;
  for (std::size_t i = 0; i < count; ++i) {
    const float s = at.back() * float(i) / float(count - 1);
    while (k + 1 < line.size() && at[k] < s) ++k;
    const float span = at[k] - at[k - 1];
    out.push_back(span > 0 ? Vector3f(line[k - 1] + (line[k] - line[k - 1]) * ((s - at[k - 1]) / span)) : line[k]);
  }
  return out;
}

// The body's profile in the plane x = const, over the shoulder from the top edge in front to the
// top edge behind, a clearance out from the body; front first.
std::optional<Polyline3> shoulderArc(const DressForm& form, float x, float topY, float clearance) {
  const body::SectionPlane plane = body::SectionPlane::through({x, topY, 0}, {1, 0, 0});
  std::optional<Polyline3> best;
  float highest = topY + 20;
  for (const body::Contour& c : form.sectionThrough(plane)) {
    const std::size_t n = c.points.size();
    std::vector<Vector3f> world;
    for (const Point2& q : c.points) world.push_back(plane.toWorld(q));
    const std::size_t top = std::size_t(std::ranges::max_element(world, {}, [](const Vector3f& p) { return p.y(); }) - world.begin());
    if (world[top].y() < highest) continue;
    highest = world[top].y();
    // Outward in the plane: to the right of a counter-clockwise contour.
    const auto outward = [&](std::size_t i) {
      const Point2 d = c.points[(i + 1) % n] - c.points[(i + n - 1) % n];
      return Vector3f(plane.toWorld(c.points[i] + Point2(d.y(), -d.x()).normalized()) - world[i]);
    };
    // Walk both ways from the top down to the edge's height.
    const auto walk = [&](int step) {
      Polyline3 side;
      std::size_t i = top;
      for (std::size_t guard = 0; guard < n; ++guard) {
        const std::size_t next = (i + n + std::size_t(step)) % n;
        side.push_back(world[i] + clearance * outward(i));
        if (world[next].y() <= topY) {
          const float t = (world[i].y() - topY) / (world[i].y() - world[next].y());
          side.push_back(world[i] + t * (world[next] - world[i]));
          return side;
        }
        i = next;
      }
      return Polyline3{};
    };
    Polyline3 a = walk(1), b = walk(-1);
    if (a.empty() || b.empty()) continue;
    if (a.back().z() < b.back().z()) std::swap(a, b);  // a ends in front
    Polyline3 arc(a.rbegin(), a.rend());
    arc.insert(arc.end(), b.begin() + 1, b.end());
    best = std::move(arc);
  }
  return best;
}

// Moves a strap's edges in, 3 mm at a time and to no less than half its width, until the planes
// there reach down from the shoulder to the top edge: on a scan the hollow under the arm can rise
// above the top edge under a strap drawn out to the shoulder's edge.
Status narrowToShoulder(const DressForm& form, Strap& strap, float topY, float clearance) {
  const Strap drawn = strap;
  const float width = strap.xHigh - strap.xLow, step = 3;
  for (float* edge : {&strap.xLow, &strap.xHigh}) {
    const float inward = edge == &strap.xLow ? step : -step;
    while (!shoulderArc(form, *edge, topY, clearance)) {
      *edge += inward;
      if (strap.xHigh - strap.xLow < 0.5f * width)
        return fail(ErrorCode::InvalidInput,
                    fmt::format("the strap drawn at x {:.0f} to {:.0f} mm finds no shoulder above the top edge", drawn.xLow, drawn.xHigh));
    }
  }
  return {};
}

// Where the ring crosses x = `x` on the side of `front` (larger z, or smaller): the edge and how far along it.
std::optional<std::pair<std::size_t, float>> ringCrossing(const TriangleMesh& mesh, const std::vector<std::uint32_t>& ring, float x, bool front, float middleZ) {
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Vector3f &a = mesh.vertices[ring[i]], &b = mesh.vertices[ring[(i + 1) % ring.size()]];
    if ((a.x() - x) * (b.x() - x) > 0 || a.x() == b.x()) continue;
    const float t = (x - a.x()) / (b.x() - a.x());
    if (((a.z() + t * (b.z() - a.z())) > middleZ) == front) return std::pair{i, t};
  }
  return std::nullopt;
}

class Sewing {
 public:
  Sewing(WovenParts& g, std::vector<std::uint32_t> ring) : g_(g), ring_(std::move(ring)) { reindex(); }

  // Which triangle runs each directed edge: again after triangles were added.
  void reindex() {
    owner_.clear();
    for (std::size_t t = 0; t < g_.mesh.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) owner_[{g_.mesh.triangles[t][k], g_.mesh.triangles[t][(k + 1) % 3]}] = t;
  }

  // A boundary node on the ring's edge `i` at `t` along it: the edge's one triangle is split in two.
  std::optional<std::uint32_t> interpolate(std::size_t i, float t) {
    const std::uint32_t a = ring_[i], b = ring_[(i + 1) % ring_.size()];
    const std::uint32_t v = std::uint32_t(g_.mesh.vertices.size());
    g_.mesh.vertices.push_back(g_.mesh.vertices[a] + t * (g_.mesh.vertices[b] - g_.mesh.vertices[a]));
    g_.vertexLevels.push_back(g_.vertexLevels[a]);
    auto owner = owner_.find({a, b});
    const bool forward = owner != owner_.end();
    if (!forward) owner = owner_.find({b, a});
    if (owner == owner_.end()) return std::nullopt;  // not an edge of the ring any more
    const std::size_t tri = owner->second;
    auto& corners = g_.mesh.triangles[tri];
    const std::uint32_t from = forward ? a : b, to = forward ? b : a;
    const std::uint32_t apex = corners[0] != from && corners[0] != to ? corners[0] : corners[1] != from && corners[1] != to ? corners[1] : corners[2];
    corners = {from, v, apex};
    g_.mesh.triangles.push_back({v, to, apex});
    g_.faceParts.push_back(g_.faceParts[tri]);
    owner_[{from, v}] = tri;
    owner_[{v, apex}] = tri;
    owner_[{apex, from}] = tri;
    owner_[{v, to}] = g_.mesh.triangles.size() - 1;
    owner_[{to, apex}] = g_.mesh.triangles.size() - 1;
    owner_[{apex, v}] = g_.mesh.triangles.size() - 1;
    ring_.insert(ring_.begin() + long(i) + 1, v);
    return v;
  }

  // The ring's vertices from node `a` to node `b` the short way round.
  std::vector<std::uint32_t> between(std::uint32_t a, std::uint32_t b) const {
    const auto ia = std::size_t(std::ranges::find(ring_, a) - ring_.begin()), ib = std::size_t(std::ranges::find(ring_, b) - ring_.begin());
    const std::size_t n = ring_.size(), forward = (ib + n - ia) % n;
    std::vector<std::uint32_t> out;
    if (forward <= n / 2)
      for (std::size_t k = 0; k <= forward; ++k) out.push_back(ring_[(ia + k) % n]);
    else
      for (std::size_t k = 0; k <= n - forward; ++k) out.push_back(ring_[(ia + n - k) % n]);
    return out;
  }

  const std::vector<std::uint32_t>& ring() const { return ring_; }
  bool hasEdge(std::uint32_t a, std::uint32_t b) const { return owner_.contains({a, b}); }

 private:
  WovenParts& g_;
  std::vector<std::uint32_t> ring_;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> owner_;
};

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

// Correspondence triangulation of two rows that start and end together: each step takes the
// shorter diagonal.
void zip(const TriangleMesh& mesh, const std::vector<std::uint32_t>& p, const std::vector<std::uint32_t>& q, Triangles& out) {
  std::size_t i = 0, j = 0;
  while (i + 1 < p.size() || j + 1 < q.size()) {
    const bool advanceP = j + 1 >= q.size() ||
                          (i + 1 < p.size() && (mesh.vertices[p[i + 1]] - mesh.vertices[q[j]]).squaredNorm() < (mesh.vertices[q[j + 1]] - mesh.vertices[p[i]]).squaredNorm());
    if (advanceP) {
      out.push_back({p[i], p[i + 1], q[j]});
      ++i;
    } else {
      out.push_back({p[i], q[j + 1], q[j]});
      ++j;
    }
  }
}

void flip(Triangles& t) {
  for (auto& c : t) std::swap(c[1], c[2]);
}

// Whether the triangles run the shared edge a-b the way its existing triangle does (they must not).
bool clashes(const Triangles& t, const Sewing& sewing) {
  for (const auto& c : t)
    for (int k = 0; k < 3; ++k)
      if (sewing.hasEdge(c[k], c[(k + 1) % 3])) return true;
  return false;
}

}  // namespace

Status sewStraps(WovenParts& g, const std::vector<std::uint32_t>& topRing, float topY, const std::vector<Strap>& straps, const DressForm& form,
                 float clearanceMm) {
  if (straps.empty()) return {};
  float middleZ = 0;
  for (std::uint32_t v : topRing) middleZ += g.mesh.vertices[v].z();
  middleZ /= float(topRing.size());
  Sewing sewing(g, topRing);
  for (Strap strap : straps) {
    if (Status s = narrowToShoulder(form, strap, topY, clearanceMm); !s) return s;
    // The strip: a row per plane across the strap, each resampled to the same points over the shoulder.
    const int columns = std::max(1, int(std::ceil((strap.xHigh - strap.xLow) / strapColumnMm)));
    std::vector<Polyline3> arcs;
    float longest = 0;
    for (int c = 0; c <= columns; ++c) {
      auto arc = shoulderArc(form, strap.xLow + (strap.xHigh - strap.xLow) * float(c) / float(columns), topY, clearanceMm);
      if (!arc) return fail(ErrorCode::InvalidInput, fmt::format("the strap at x {:.0f} to {:.0f} mm finds no shoulder above the top edge", strap.xLow, strap.xHigh));
      float l = 0;
      for (std::size_t i = 1; i < arc->size(); ++i) l += ((*arc)[i] - (*arc)[i - 1]).norm();
      longest = std::max(longest, l);
      arcs.push_back(std::move(*arc));
    }
    const std::size_t rows = std::max<std::size_t>(4, std::size_t(std::ceil(longest / strapRowMm)) + 1);
    // Boundary nodes where the strap's edges cross the ring, in front and behind.
    std::array<std::uint32_t, 2> front{}, back{};
    for (int e = 0; e < 2; ++e) {
      const float x = e == 0 ? strap.xLow : strap.xHigh;
      for (bool isFront : {true, false}) {
        auto at = ringCrossing(g.mesh, sewing.ring(), x, isFront, middleZ);
        if (!at) return fail(ErrorCode::InvalidInput, fmt::format("the strap's edge at x {:.0f} mm does not cross the garment's top edge", x));
        const auto node = sewing.interpolate(at->first, at->second);
        if (!node) return fail(ErrorCode::InvalidInput, fmt::format("the strap's edge at x {:.0f} mm meets another strap on the top edge", x));
        (isFront ? front : back)[std::size_t(e)] = *node;
      }
    }
    // Rows 1 to rows - 2 of the strip are its own; its first and last rows are the ring's.
    std::vector<std::vector<std::uint32_t>> grid(rows);
    grid.front() = sewing.between(front[0], front[1]);
    grid.back() = sewing.between(back[0], back[1]);
    std::vector<Polyline3> even;
    for (const Polyline3& arc : arcs) even.push_back(resampled(arc, rows));
    for (std::size_t r = 1; r + 1 < rows; ++r)
      for (const Polyline3& arc : even) {
        grid[r].push_back(std::uint32_t(g.mesh.vertices.size()));
        g.mesh.vertices.push_back(arc[r]);
        g.vertexLevels.push_back(g.vertexLevels[front[0]]);
      }
    Triangles strip;
    for (std::size_t r = 0; r + 1 < rows; ++r) zip(g.mesh, grid[r], grid[r + 1], strip);
    if (clashes(strip, sewing)) flip(strip);
    if (clashes(strip, sewing)) return fail(ErrorCode::InvalidInput, "a strap could not be sewn on consistently: its ends are twisted");
    for (const auto& t : strip) {
      g.mesh.triangles.push_back(t);
      g.faceParts.push_back(body::BodyPart::Chest);
    }
    sewing.reindex();  // the next strap must not clash with this one
  }
  return {};
}

}  // namespace scanstation::garment
