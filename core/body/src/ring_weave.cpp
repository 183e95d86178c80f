#include "scanstation/body/ring_weave.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "scanstation/common/parallel.hpp"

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
Loop composite(const std::vector<const Loop*>& loops, bool facingUp, std::vector<Quad>& quads) {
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

class Weaver {
 public:
  Weaver(const RingStack& stack, unsigned threads) : stack_(stack), threads_(threads) {}

  WovenRings run(RingEnds ends) {
    const std::size_t levels = stack_.levels.size();
    loops_.resize(levels);
    for (std::size_t k = 0; k < levels; ++k) {
      loops_[k].resize(stack_.levels[k].rings.size());
      for (std::uint32_t r = 0; r < loops_[k].size(); ++r)
        if (linked(k, r)) number(k, r);
    }
    // Weaving is per pair of levels, on all cores; the strips are joined in level order.
    std::vector<std::vector<Triangle>> strips(levels);
    std::vector<std::vector<Quad>> stripQuads(levels);
    (void)parallelFor(levels > 0 ? levels - 1 : 0, threads_, [&](std::size_t k) -> Status {
      weave(k, strips[k], stripQuads[k]);
      return {};
    });
    std::vector<Triangle> triangles;
    std::vector<Quad> quads;
    for (std::size_t k = 0; k < levels; ++k) {
      triangles.insert(triangles.end(), strips[k].begin(), strips[k].end());
      quads.insert(quads.end(), stripQuads[k].begin(), stripQuads[k].end());
    }
    // Two rings that branch apart and join again at the next level are joined there twice,
    // facing up and facing down, by the same quad: the pair cancels, leaving the rings one
    // loop both ways.
    std::ranges::sort(quads, {}, &Quad::key);
    for (std::size_t q = 0; q < quads.size(); ++q) {
      if (q + 1 < quads.size() && quads[q + 1].key == quads[q].key) {
        ++q;
        continue;
      }
      triangles.insert(triangles.end(), quads[q].triangles.begin(), quads[q].triangles.end());
    }
    if (ends == RingEnds::Capped)
      for (std::size_t k = 0; k < levels; ++k)
        for (std::uint32_t r = 0; r < loops_[k].size(); ++r) {
          if (!linked(k, r)) continue;
          if (above(k, r).empty()) capLoop(loops_[k][r], true, triangles);
          if (below(k, r).empty()) capLoop(loops_[k][r], false, triangles);
        }
    out_.mesh.triangles = std::move(triangles);
    return std::move(out_);
  }

 private:
  std::vector<std::uint32_t> above(std::size_t k, std::uint32_t r) const {
    std::vector<std::uint32_t> found;
    if (k < stack_.links.size())
      for (const SliceLink& link : stack_.links[k])
        if (link.lower == r) found.push_back(link.upper);
    return found;
  }
  std::vector<std::uint32_t> below(std::size_t k, std::uint32_t r) const {
    std::vector<std::uint32_t> found;
    if (k > 0)
      for (const SliceLink& link : stack_.links[k - 1])
        if (link.upper == r) found.push_back(link.lower);
    return found;
  }
  bool linked(std::size_t k, std::uint32_t r) const { return !above(k, r).empty() || !below(k, r).empty(); }

  void number(std::size_t k, std::uint32_t r) {
    Loop& loop = loops_[k][r];
    loop.points = stack_.levels[k].rings[r];
    for (std::uint32_t i = 0; i < loop.points.size(); ++i) {
      loop.ids.push_back(std::uint32_t(out_.mesh.vertices.size()));
      out_.mesh.vertices.emplace_back(loop.points[i].y(), stack_.levels[k].y, loop.points[i].x());
      out_.origins.push_back({std::uint32_t(k), r, i});
    }
  }

  // Triangles between level k and k + 1, per connected group of linked rings.
  void weave(std::size_t k, std::vector<Triangle>& out, std::vector<Quad>& quads) const {
    const std::size_t lowerCount = loops_[k].size();
    const std::size_t total = lowerCount + loops_[k + 1].size();
    std::vector<std::size_t> parent(total);
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](std::size_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (const SliceLink& link : stack_.links[k]) parent[root(link.lower)] = root(lowerCount + link.upper);
    std::vector<std::vector<const Loop*>> lower(total), upper(total);
    for (std::uint32_t r = 0; r < lowerCount; ++r)
      if (!above(k, r).empty()) lower[root(r)].push_back(&loops_[k][r]);
    for (std::uint32_t r = 0; r < loops_[k + 1].size(); ++r)
      if (!below(k + 1, r).empty()) upper[root(lowerCount + r)].push_back(&loops_[k + 1][r]);
    for (std::size_t g = 0; g < total; ++g)
      if (!lower[g].empty() && !upper[g].empty())
        tileLoops(composite(lower[g], false, quads), composite(upper[g], true, quads), stack_.levels[k + 1].y - stack_.levels[k].y,
                  lower[g].size() > 1 || upper[g].size() > 1, out, out_.mesh.vertices);
  }

  const RingStack& stack_;
  unsigned threads_;
  std::vector<std::vector<Loop>> loops_;
  WovenRings out_;
};

}  // namespace

WovenRings weaveRings(const RingStack& stack, RingEnds ends, unsigned threads) { return Weaver(stack, threads).run(ends); }

}  // namespace scanstation::body
