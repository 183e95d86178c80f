#include "scanstation/body/body_surface.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace scanstation::body {
namespace {

using Triangle = std::array<std::uint32_t, 3>;

// A closed sequence of surface vertices: one sampled contour, or several joined by bridges.
struct Loop {
  std::vector<std::uint32_t> ids;
  std::vector<Point2> points;
};

// Correspondence triangulation of two closed loops (Christiansen & Sederberg's greedy rule for
// Meyers' tiling): from the nearest pair of starts, always take the shorter of the two next
// diagonals. (Matching by arc length instead folds triangles where one contour has a notch the
// other has not -- lips, toes -- and measured four times the self-intersections.)
void tileLoops(const Loop& lower, const Loop& upper, std::vector<Triangle>& out) {
  const std::size_t n = lower.ids.size(), m = upper.ids.size();
  std::size_t shift = 0;
  for (std::size_t j = 1; j < m; ++j)
    if ((upper.points[j] - lower.points[0]).squaredNorm() < (upper.points[shift] - lower.points[0]).squaredNorm()) shift = j;
  auto L = [&](std::size_t i) { return lower.ids[i % n]; };
  auto U = [&](std::size_t j) { return upper.ids[(shift + j) % m]; };
  auto pl = [&](std::size_t i) { return lower.points[i % n]; };
  auto pu = [&](std::size_t j) { return upper.points[(shift + j) % m]; };
  std::size_t i = 0, j = 0;
  while (i < n || j < m) {
    if (i < n && (j == m || (pu(j) - pl(i + 1)).squaredNorm() <= (pu(j + 1) - pl(i)).squaredNorm())) {
      out.push_back({L(i), L(i + 1), U(j)});
      ++i;
    } else {
      out.push_back({L(i), U(j + 1), U(j)});
      ++j;
    }
  }
}

// Ear clipping of a counter-clockwise polygon; `up` false reverses the triangles (a cap facing down).
void capLoop(const Loop& loop, bool up, std::vector<Triangle>& out) {
  std::vector<std::size_t> left(loop.ids.size());
  std::iota(left.begin(), left.end(), 0);
  auto cross = [](const Point2& a, const Point2& b, const Point2& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  };
  auto emit = [&](std::size_t a, std::size_t b, std::size_t c) {
    if (up) out.push_back({loop.ids[a], loop.ids[b], loop.ids[c]});
    else out.push_back({loop.ids[a], loop.ids[c], loop.ids[b]});
  };
  while (left.size() > 3) {
    bool clipped = false;
    for (std::size_t k = 0; k < left.size() && !clipped; ++k) {
      const std::size_t a = left[(k + left.size() - 1) % left.size()], b = left[k], c = left[(k + 1) % left.size()];
      const Point2 &pa = loop.points[a], &pb = loop.points[b], &pc = loop.points[c];
      if (cross(pa, pb, pc) <= 0) continue;  // reflex
      bool empty = true;
      for (std::size_t other : left) {
        if (other == a || other == b || other == c) continue;
        const Point2& p = loop.points[other];
        if (cross(pa, pb, p) >= 0 && cross(pb, pc, p) >= 0 && cross(pc, pa, p) >= 0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      emit(a, b, c);
      left.erase(left.begin() + std::ptrdiff_t(k));
      clipped = true;
    }
    if (!clipped) {  // numerically flat: fan the rest
      for (std::size_t k = 1; k + 1 < left.size(); ++k) emit(left[0], left[k], left[k + 1]);
      return;
    }
  }
  if (left.size() == 3) emit(left[0], left[1], left[2]);
}

class SurfaceBuilder {
 public:
  SurfaceBuilder(const SliceStack& stack, const Segmentation& seg, const LevelOfDetail& lod)
      : stack_(stack), seg_(seg), lod_(lod) {}

  Result<BodySurface> run() {
    splitX_ = {lateralEdge(Left), lateralEdge(Right)};
    const std::size_t slices = stack_.slices.size();
    rings_.resize(slices);
    for (std::size_t k = 0; k < slices; ++k) {
      rings_[k].resize(stack_.slices[k].contours.size());
      for (std::uint32_t c = 0; c < stack_.slices[k].contours.size(); ++c)
        if (linked(k, c)) rings_[k][c] = makeRing(k, c);
    }
    std::vector<Triangle> triangles;
    for (std::size_t k = 0; k + 1 < slices; ++k) weave(k, triangles);
    for (std::size_t k = 0; k < slices; ++k) {
      for (std::uint32_t c = 0; c < stack_.slices[k].contours.size(); ++c) {
        if (!linked(k, c)) continue;
        if (stack_.linkedAbove(k, c).empty()) capLoop(rings_[k][c], true, triangles);
        if (stack_.linkedBelow(k, c).empty()) capLoop(rings_[k][c], false, triangles);
      }
    }
    surface_.mesh.triangles = std::move(triangles);
    for (const Triangle& t : surface_.mesh.triangles) {
      const BodyPart a = surface_.vertexParts[t[0]], b = surface_.vertexParts[t[1]], c = surface_.vertexParts[t[2]];
      surface_.faceParts.push_back(b == c ? b : a);
    }
    if (surface_.mesh.triangles.empty()) return fail(ErrorCode::InvalidInput, "no surface could be woven from the sections");
    return std::move(surface_);
  }

 private:
  bool linked(std::size_t k, std::uint32_t c) const {
    return !stack_.linkedAbove(k, c).empty() || !stack_.linkedBelow(k, c).empty();
  }

  // The torso's side at the armpit: the lateral extreme of the trunk's section just below it.
  float lateralEdge(Side side) const {
    float best = 0;
    float bestY = -1e9f;
    for (const ContourRef& r : seg_.trunk) {
      const float y = stack_.slices[r.slice].y;
      if (y >= seg_.armpitY[side] || y <= bestY) continue;
      bestY = y;
      const auto& points = stack_.slices[r.slice].contours[r.contour].points;
      best = points[0].y();
      for (const Point2& q : points) best = side == Left ? std::max(best, q.y()) : std::min(best, q.y());
    }
    return best;
  }

  BodyPart vertexPart(BodyPart contourPart, const Point2& q) const {
    if (contourPart != BodyPart::Chest) return contourPart;
    if (q.y() > splitX_[Left]) return BodyPart::LeftArm;
    if (q.y() < splitX_[Right]) return BodyPart::RightArm;
    return contourPart;
  }

  Loop makeRing(std::size_t k, std::uint32_t c) {
    const Contour& contour = stack_.slices[k].contours[c];
    const BodyPart part = seg_.parts[k][c];
    // Shoulder sections: split where the armpits' vertical lines cross them (three centroids).
    std::vector<std::uint32_t> splits;
    if (part == BodyPart::Chest) {
      for (std::uint32_t i = 0; i < contour.size(); ++i) {
        const BodyPart a = vertexPart(part, contour.points[i]), b = vertexPart(part, contour.points[(i + 1) % contour.size()]);
        if (a != b) splits.push_back(i);
      }
    }
    const std::vector<std::uint32_t> kept = sampleContour(contour, lod_[part], lod_.maxDeviationMm, splits);
    Loop ring;
    const float y = stack_.slices[k].y;
    for (std::uint32_t i : kept) {
      const Point2& q = contour.points[i];
      ring.ids.push_back(std::uint32_t(surface_.mesh.vertices.size()));
      ring.points.push_back(q);
      surface_.mesh.vertices.emplace_back(q.y(), y, q.x());
      surface_.vertexParts.push_back(vertexPart(part, q));
    }
    return ring;
  }

  // Several contours as one loop, joined along a minimum spanning tree of closest point pairs.
  // Each join is a flat quad between an edge of one contour and the facing edge of the other
  // (the floor of the crotch, the top of an armpit): the loop leaves the first contour at the
  // quad's one side and comes back at its other, so no vertex is visited twice and every edge
  // keeps exactly two triangles. `facing` is the side the quads face: down where contours merge
  // going up, up where they split.
  Loop composite(const std::vector<const Loop*>& loops, bool facingUp, std::vector<Triangle>& out) const {
    if (loops.size() == 1) return *loops[0];
    struct Bridge {
      std::size_t at, child, childAt;
    };
    std::vector<std::vector<Bridge>> children(loops.size());
    std::vector<std::vector<std::uint8_t>> taken(loops.size());
    for (std::size_t a = 0; a < loops.size(); ++a) taken[a].assign(loops[a]->ids.size(), 0);
    std::vector<std::uint8_t> inTree(loops.size(), 0);
    std::size_t root = 0;
    for (std::size_t a = 1; a < loops.size(); ++a)
      if (std::abs(signedArea(loops[a]->points)) > std::abs(signedArea(loops[root]->points))) root = a;
    inTree[root] = 1;
    for (std::size_t added = 1; added < loops.size(); ++added) {
      float best = 1e30f;
      Bridge bridge{0, 0, 0};
      std::size_t parent = 0;
      for (std::size_t a = 0; a < loops.size(); ++a) {
        if (!inTree[a]) continue;
        const std::size_t na = loops[a]->ids.size();
        for (std::size_t b = 0; b < loops.size(); ++b) {
          if (inTree[b]) continue;
          const std::size_t nb = loops[b]->ids.size();
          for (std::size_t i = 0; i < na; ++i) {
            if (taken[a][i] || taken[a][(i + 1) % na]) continue;
            for (std::size_t j = 0; j < nb; ++j) {
              const float d = (loops[a]->points[i] - loops[b]->points[j]).squaredNorm();
              if (d < best) {
                best = d;
                bridge = {i, b, j};
                parent = a;
              }
            }
          }
        }
      }
      if (best == 1e30f) break;  // no free edge left: the rest stay unjoined (and are capped)
      const std::size_t na = loops[parent]->ids.size(), nb = loops[bridge.child]->ids.size();
      taken[parent][bridge.at] = taken[parent][(bridge.at + 1) % na] = 1;
      taken[bridge.child][bridge.childAt] = taken[bridge.child][(bridge.childAt + nb - 1) % nb] = 1;
      inTree[bridge.child] = 1;
      children[parent].push_back(bridge);
      // The quad c[i], c[i+1], d[j-1], d[j], facing the open side.
      const Loop& c = *loops[parent];
      const Loop& d = *loops[bridge.child];
      const std::size_t i = bridge.at, i1 = (i + 1) % na, j = bridge.childAt, j0 = (j + nb - 1) % nb;
      const bool upward = (c.points[i1] - c.points[i]).x() * (d.points[j0] - c.points[i]).y() -
                              (c.points[i1] - c.points[i]).y() * (d.points[j0] - c.points[i]).x() >
                          0;
      if (upward == facingUp) {
        out.push_back({c.ids[i], c.ids[i1], d.ids[j0]});
        out.push_back({c.ids[i], d.ids[j0], d.ids[j]});
      } else {
        out.push_back({c.ids[i], d.ids[j0], c.ids[i1]});
        out.push_back({c.ids[i], d.ids[j], d.ids[j0]});
      }
    }
    Loop joined;
    auto walk = [&](auto&& self, std::size_t loop, std::size_t start) -> void {
      const std::size_t n = loops[loop]->ids.size();
      for (std::size_t t = 0; t < n; ++t) {
        const std::size_t i = (start + t) % n;
        joined.ids.push_back(loops[loop]->ids[i]);
        joined.points.push_back(loops[loop]->points[i]);
        for (const Bridge& b : children[loop])
          if (b.at == i) self(self, b.child, b.childAt);
      }
    };
    walk(walk, root, 0);
    // Loops left unjoined (none in practice) would be lost here; they are the root's siblings.
    return joined;
  }

  // Triangles between slice k and k + 1, per connected group of linked contours.
  void weave(std::size_t k, std::vector<Triangle>& out) const {
    const std::size_t lowerCount = stack_.slices[k].contours.size();
    const std::size_t total = lowerCount + stack_.slices[k + 1].contours.size();
    std::vector<std::size_t> parent(total);
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](std::size_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (const SliceLink& link : stack_.links[k]) parent[root(link.lower)] = root(lowerCount + link.upper);
    std::vector<std::vector<const Loop*>> lower(total), upper(total);
    for (std::uint32_t c = 0; c < lowerCount; ++c)
      if (!stack_.linkedAbove(k, c).empty()) lower[root(c)].push_back(&rings_[k][c]);
    for (std::uint32_t c = 0; c < stack_.slices[k + 1].contours.size(); ++c)
      if (!stack_.linkedBelow(k + 1, c).empty()) upper[root(lowerCount + c)].push_back(&rings_[k + 1][c]);
    for (std::size_t g = 0; g < total; ++g)
      if (!lower[g].empty() && !upper[g].empty())
        tileLoops(composite(lower[g], false, out), composite(upper[g], true, out), out);
  }

  const SliceStack& stack_;
  const Segmentation& seg_;
  const LevelOfDetail& lod_;
  std::array<float, 2> splitX_{};
  std::vector<std::vector<Loop>> rings_;
  BodySurface surface_;
};

}  // namespace

Result<BodySurface> buildBodySurface(const SliceStack& stack, const Segmentation& segmentation, const LevelOfDetail& lod) {
  if (Status valid = lod.validate(); !valid) return fail(valid.error());
  return SurfaceBuilder(stack, segmentation, lod).run();
}

}  // namespace scanstation::body
