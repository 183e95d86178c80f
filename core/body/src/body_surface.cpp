#include "scanstation/body/body_surface.hpp"

#include "scanstation/common/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace scanstation::body {
namespace {

using Triangle = std::array<std::uint32_t, 3>;

// A closed sequence of surface vertices: one sampled contour, or several joined by bridges.
struct Loop {
  std::vector<std::uint32_t> ids;
  std::vector<Point2> points;
};

// Correspondence triangulation of two closed loops (Meyers et al.; Fuchs, Kedem & Uselton's
// optimal tiling): from the nearest pair of starts, the monotone tiling of least total area,
// by dynamic programming over (i, j). Greedy rules (shortest diagonal, arc length) run ahead on
// one loop where the other is pinched -- a crotch just merged, lips -- and fold triangles across.
float tileFrom(const Loop& lower, std::size_t lowerStart, const Loop& upper, float rise, std::vector<Triangle>& strip) {
  const std::size_t n = lower.ids.size(), m = upper.ids.size();
  std::size_t shift = 0;
  const Point2 start = lower.points[lowerStart];
  for (std::size_t j = 1; j < m; ++j)
    if ((upper.points[j] - start).squaredNorm() < (upper.points[shift] - start).squaredNorm()) shift = j;
  auto pl = [&](std::size_t i) {
    const Point2& q = lower.points[(lowerStart + i) % n];
    return Eigen::Vector3f(q.x(), 0, q.y());
  };
  auto pu = [&](std::size_t j) {
    const Point2& q = upper.points[(shift + j) % m];
    return Eigen::Vector3f(q.x(), rise, q.y());
  };
  auto area = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
    return (b - a).cross(c - a).norm();
  };
  // cost[i][j]: least area tiling L[0..i] against U[0..j]; step: 1 advanced lower, 0 upper.
  const std::size_t width = m + 1;
  std::vector<float> cost((n + 1) * width, std::numeric_limits<float>::infinity());
  std::vector<std::uint8_t> step((n + 1) * width, 0);
  cost[0] = 0;
  for (std::size_t i = 0; i <= n; ++i) {
    for (std::size_t j = 0; j <= m; ++j) {
      const std::size_t at = i * width + j;
      if (i > 0) {
        const float c = cost[(i - 1) * width + j] + area(pl(i - 1), pl(i), pu(j));
        if (c < cost[at]) {
          cost[at] = c;
          step[at] = 1;
        }
      }
      if (j > 0) {
        const float c = cost[i * width + j - 1] + area(pl(i), pu(j), pu(j - 1));
        if (c < cost[at]) {
          cost[at] = c;
          step[at] = 0;
        }
      }
    }
  }
  auto L = [&](std::size_t i) { return lower.ids[(lowerStart + i) % n]; };
  auto U = [&](std::size_t j) { return upper.ids[(shift + j) % m]; };
  strip.clear();
  for (std::size_t i = n, j = m; i > 0 || j > 0;) {
    if (step[i * width + j] == 1) {
      strip.push_back({L(i - 1), L(i), U(j)});
      --i;
    } else {
      strip.push_back({L(i), U(j), U(j - 1)});
      --j;
    }
  }
  return cost.back();
}

// Where contours branch, the tiling from one pair of starts may fold; a few starts round the
// loop are tried and the least area kept (the optimum of Fuchs et al. over all starts).
// So are they where the first tiling has a diagonal far longer than the loops' own edges.
void tileLoops(const Loop& lower, const Loop& upper, float rise, bool branching, std::vector<Triangle>& out,
               const std::vector<Eigen::Vector3f>& vertices) {
  std::vector<Triangle> best, strip;
  float bestCost = tileFrom(lower, 0, upper, rise, best);
  if (!branching) {
    const float edge = (perimeter(lower.points) / float(lower.ids.size()) + perimeter(upper.points) / float(upper.ids.size())) / 2;
    float longest = 0;
    for (const Triangle& t : best)
      for (int k = 0; k < 3; ++k) longest = std::max(longest, (vertices[t[std::size_t(k)]] - vertices[t[std::size_t((k + 1) % 3)]]).norm());
    branching = longest > 2 * (edge + rise);
  }
  const std::size_t starts = branching ? std::min<std::size_t>(8, lower.ids.size()) : 1;
  for (std::size_t s = 1; s < starts; ++s) {
    const float cost = tileFrom(lower, s * lower.ids.size() / starts, upper, rise, strip);
    if (cost < bestCost) {
      bestCost = cost;
      best.swap(strip);
    }
  }
  out.insert(out.end(), best.begin(), best.end());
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

// Notches narrower than `width` and at most `depth` deep -- between toes, the slit of the lips --
// are bridged at their mouth: between contours a few mm apart no tiling can follow a notch that
// opens or closes, and sampling its two sides can cross them. The model keeps the body's shape
// at its sampling.
Contour withoutNotches(const Contour& contour, float width = 4.0f, float depth = 60.0f) {
  const std::vector<Point2>& p = contour.points;
  const std::size_t n = p.size();
  std::vector<std::uint8_t> dropped(n, 0);
  for (std::size_t a = 0; a < n; ++a) {
    if (dropped[a]) continue;
    float path = 0;
    std::size_t mouth = a;
    for (std::size_t step = 1; step < n / 2 && path < 2 * depth; ++step) {
      const std::size_t b = (a + step) % n;
      path += (p[b] - p[(b + n - 1) % n]).norm();
      if (path >= 3 * width && (p[b] - p[a]).norm() < width) mouth = b;  // the farthest such b
    }
    for (std::size_t k = (a + 1) % n; mouth != a && k != mouth; k = (k + 1) % n) dropped[k] = 1;
  }
  Contour kept;
  for (std::size_t k = 0; k < n; ++k)
    if (!dropped[k]) {
      kept.points.push_back(p[k]);
      kept.bridged.push_back(contour.bridged[k]);
    }
  return kept.size() >= 3 ? kept : contour;
}

class SurfaceBuilder {
 public:
  SurfaceBuilder(const SliceStack& stack, const Segmentation& seg, const LevelOfDetail& lod, unsigned threads)
      : stack_(stack), seg_(seg), lod_(lod), threads_(threads) {}

  Result<BodySurface> run() {
    splitX_ = {lateralEdge(Left), lateralEdge(Right)};
    markBody();
    const std::size_t slices = stack_.slices.size();
    // Sampling and weaving are per slice and per pair of slices, on all cores; vertices are
    // numbered in slice order afterwards, so the mesh is the same on any number of threads.
    rings_.resize(slices);
    (void)parallelFor(slices, threads_, [&](std::size_t k) -> Status {
      rings_[k].resize(stack_.slices[k].contours.size());
      for (std::uint32_t c = 0; c < stack_.slices[k].contours.size(); ++c)
        if (woven(k, c)) rings_[k][c] = sampleRing(k, c);
      return {};
    });
    for (std::size_t k = 0; k < slices; ++k)
      for (std::uint32_t c = 0; c < rings_[k].size(); ++c) numberRing(k, c);
    std::vector<std::vector<Triangle>> strips(slices);
    std::vector<std::vector<Quad>> stripQuads(slices);
    (void)parallelFor(slices > 0 ? slices - 1 : 0, threads_, [&](std::size_t k) -> Status {
      weave(k, strips[k], stripQuads[k]);
      return {};
    });
    std::vector<Triangle> triangles;
    std::vector<Quad> quads;
    for (std::size_t k = 0; k < slices; ++k) {
      triangles.insert(triangles.end(), strips[k].begin(), strips[k].end());
      quads.insert(quads.end(), stripQuads[k].begin(), stripQuads[k].end());
    }
    // Two contours that branch apart and join again at the next slice are joined there twice,
    // facing up and facing down, by the same quad: the pair cancels, leaving the contours one
    // loop both ways.
    std::ranges::sort(quads, {}, &Quad::key);
    for (std::size_t q = 0; q < quads.size(); ++q) {
      if (q + 1 < quads.size() && quads[q + 1].key == quads[q].key) {
        ++q;
        continue;
      }
      triangles.insert(triangles.end(), quads[q].triangles.begin(), quads[q].triangles.end());
    }
    for (std::size_t k = 0; k < slices; ++k) {
      for (std::uint32_t c = 0; c < stack_.slices[k].contours.size(); ++c) {
        if (!woven(k, c)) continue;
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
  // The body is what the trunk's sections are linked to, transitively. Pieces of a scan linked to
  // none of it (a fingertip seen apart from its hand) are not woven: the body is one surface.
  void markBody() {
    inBody_.resize(stack_.slices.size());
    for (std::size_t k = 0; k < stack_.slices.size(); ++k) inBody_[k].assign(stack_.slices[k].contours.size(), 0);
    std::vector<ContourRef> todo = seg_.trunk;
    while (!todo.empty()) {
      const ContourRef r = todo.back();
      todo.pop_back();
      if (inBody_[r.slice][r.contour]) continue;
      inBody_[r.slice][r.contour] = 1;
      for (std::uint32_t up : stack_.linkedAbove(r.slice, r.contour)) todo.push_back({std::uint32_t(r.slice + 1), up});
      for (std::uint32_t down : stack_.linkedBelow(r.slice, r.contour)) todo.push_back({std::uint32_t(r.slice - 1), down});
    }
  }

  // A contour is woven when it is part of the body and linked to a neighbouring section.
  bool woven(std::size_t k, std::uint32_t c) const {
    return inBody_[k][c] && (!stack_.linkedAbove(k, c).empty() || !stack_.linkedBelow(k, c).empty());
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

  // The ring's kept points (ids are given by numberRing).
  Loop sampleRing(std::size_t k, std::uint32_t c) const {
    const Contour contour = withoutNotches(stack_.slices[k].contours[c]);
    const BodyPart part = seg_.parts[k][c];
    // Shoulder sections: split where the armpits' vertical lines cross them (three centroids).
    std::vector<std::uint32_t> splits;
    if (part == BodyPart::Chest) {
      for (std::uint32_t i = 0; i < contour.size(); ++i) {
        const BodyPart a = vertexPart(part, contour.points[i]), b = vertexPart(part, contour.points[(i + 1) % contour.size()]);
        if (a != b) splits.push_back(i);
      }
    }
    Loop ring;
    for (std::uint32_t i : sampleContour(contour, lod_[part], lod_.maxDeviationMm, splits)) ring.points.push_back(contour.points[i]);
    return ring;
  }

  void numberRing(std::size_t k, std::uint32_t c) {
    Loop& ring = rings_[k][c];
    const BodyPart part = seg_.parts[k][c];
    const float y = stack_.slices[k].y;
    for (const Point2& q : ring.points) {
      ring.ids.push_back(std::uint32_t(surface_.mesh.vertices.size()));
      surface_.mesh.vertices.emplace_back(q.y(), y, q.x());
      surface_.vertexParts.push_back(vertexPart(part, q));
    }
  }

  // A flat join between two contours of one slice (see composite).
  struct Quad {
    std::array<std::uint32_t, 4> key;
    std::array<Triangle, 2> triangles;
  };

  // Several contours as one loop, joined along a minimum spanning tree of closest point pairs.
  // Each join is a flat quad between an edge of one contour and the facing edge of the other
  // (the floor of the crotch, the top of an armpit): the loop leaves the first contour at the
  // quad's one side and comes back at its other, so no vertex is visited twice and every edge
  // keeps exactly two triangles. `facing` is the side the quads face: down where contours merge
  // going up, up where they split.
  Loop composite(const std::vector<const Loop*>& loops, bool facingUp, std::vector<Quad>& quads) const {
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
      Quad quad;
      if (upward == facingUp) quad.triangles = {{{c.ids[i], c.ids[i1], d.ids[j0]}, {c.ids[i], d.ids[j0], d.ids[j]}}};
      else quad.triangles = {{{c.ids[i], d.ids[j0], c.ids[i1]}, {c.ids[i], d.ids[j], d.ids[j0]}}};
      quad.key = {c.ids[i], c.ids[i1], d.ids[j0], d.ids[j]};
      std::ranges::sort(quad.key);
      quads.push_back(quad);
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
  void weave(std::size_t k, std::vector<Triangle>& out, std::vector<Quad>& quads) const {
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
      if (inBody_[k][c] && !stack_.linkedAbove(k, c).empty()) lower[root(c)].push_back(&rings_[k][c]);
    for (std::uint32_t c = 0; c < stack_.slices[k + 1].contours.size(); ++c)
      if (inBody_[k + 1][c] && !stack_.linkedBelow(k + 1, c).empty()) upper[root(lowerCount + c)].push_back(&rings_[k + 1][c]);
    for (std::size_t g = 0; g < total; ++g)
      if (!lower[g].empty() && !upper[g].empty())
        tileLoops(composite(lower[g], false, quads), composite(upper[g], true, quads), stack_.slices[k + 1].y - stack_.slices[k].y,
                  lower[g].size() > 1 || upper[g].size() > 1, out, surface_.mesh.vertices);
  }

  const SliceStack& stack_;
  const Segmentation& seg_;
  const LevelOfDetail& lod_;
  unsigned threads_;
  std::array<float, 2> splitX_{};
  std::vector<std::vector<Loop>> rings_;
  std::vector<std::vector<std::uint8_t>> inBody_;  // per slice, per contour
  BodySurface surface_;
};

}  // namespace

Result<BodySurface> buildBodySurface(const SliceStack& stack, const Segmentation& segmentation, const LevelOfDetail& lod,
                                     unsigned threads) {
  if (Status valid = lod.validate(); !valid) return fail(valid.error());
  return SurfaceBuilder(stack, segmentation, lod, threads).run();
}

}  // namespace scanstation::body
