#include "zero_contours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace scanstation::body {

void ScalarGrid::reset(int w, int h, float cellSize, const Point2& at) {
  width = w;
  height = h;
  cell = cellSize;
  origin = at;
  value.assign(std::size_t(w) * std::size_t(h), 0.0f);
  known.assign(std::size_t(w) * std::size_t(h), 0);
}

namespace {

constexpr std::uint32_t none = 0xffffffffu;

// Edge ids: 2 * node + 0 for the edge to the node at (i + 1, j), + 1 for the one to (i, j + 1).
struct SquareEdges {
  std::array<std::size_t, 4> id;    // counter-clockwise: bottom, right, top, left
  std::array<std::size_t, 4> from;  // node indices along the counter-clockwise walk
  std::array<std::size_t, 4> to;
};

SquareEdges squareEdges(const ScalarGrid& g, int i, int j) {
  const std::size_t n00 = g.index(i, j), n10 = g.index(i + 1, j), n11 = g.index(i + 1, j + 1), n01 = g.index(i, j + 1);
  return {{2 * n00, 2 * n10 + 1, 2 * n01, 2 * n00 + 1}, {n00, n10, n11, n01}, {n10, n11, n01, n00}};
}

bool inside(float value) { return value < 0; }

// next[edge]: the crossed edge that the contour through `edge` runs to, with the inside on its left.
std::vector<std::uint32_t> linkCrossings(const ScalarGrid& grid) {
  std::vector<std::uint32_t> next(2 * grid.value.size(), none);
  for (int j = 0; j + 1 < grid.height; ++j) {
    for (int i = 0; i + 1 < grid.width; ++i) {
      const SquareEdges e = squareEdges(grid, i, j);
      if (!(grid.known[e.from[0]] && grid.known[e.from[1]] && grid.known[e.from[2]] && grid.known[e.from[3]])) continue;
      int exits[2], entries[2], exitCount = 0, entryCount = 0;
      for (int k = 0; k < 4; ++k) {
        const bool a = inside(grid.value[e.from[k]]), b = inside(grid.value[e.to[k]]);
        if (a && !b) exits[exitCount++] = k;
        if (!a && b) entries[entryCount++] = k;
      }
      if (exitCount == 0) continue;
      if (exitCount == 1) {
        next[e.id[exits[0]]] = std::uint32_t(e.id[entries[0]]);
        continue;
      }
      // A saddle: the centre's sign says whether the inside corners connect through it. Connected:
      // each exit runs to the next entry counter-clockwise; apart: to the next one clockwise.
      float centre = 0;
      for (int k = 0; k < 4; ++k) centre += grid.value[e.from[k]];
      const bool connected = inside(centre);
      for (int x = 0; x < 2; ++x) {
        const int k = exits[x];
        int best = -1;
        for (int step = 1; step < 4 && best < 0; ++step) {
          const int m = connected ? (k + step) % 4 : (k + 4 - step) % 4;
          if (m == entries[0] || m == entries[1]) best = m;
        }
        next[e.id[k]] = std::uint32_t(e.id[best]);
      }
    }
  }
  return next;
}

Point2 crossingPoint(const ScalarGrid& grid, std::size_t edge) {
  const std::size_t a = edge / 2;
  const std::size_t b = edge % 2 == 0 ? a + 1 : a + std::size_t(grid.width);
  const float fa = grid.value[a], fb = grid.value[b];
  const float t = fa / (fa - fb);
  const int i = int(a % std::size_t(grid.width)), j = int(a / std::size_t(grid.width));
  const Point2 pa = grid.node(i, j);
  const Point2 pb = edge % 2 == 0 ? grid.node(i + 1, j) : grid.node(i, j + 1);
  return pa + t * (pb - pa);
}

struct Chain {
  std::vector<Point2> points;
  bool closed = false;
};

std::vector<Chain> followChains(const ScalarGrid& grid, std::vector<std::uint32_t> next) {
  std::vector<std::uint8_t> hasPrevious(next.size(), 0);
  for (std::uint32_t to : next)
    if (to != none) hasPrevious[to] = 1;
  std::vector<Chain> chains;
  auto follow = [&](std::size_t start) {
    Chain chain;
    std::size_t edge = start;
    while (true) {
      chain.points.push_back(crossingPoint(grid, edge));
      const std::uint32_t following = next[edge];
      next[edge] = none;
      if (following == none) break;
      if (following == start) {
        chain.closed = true;
        break;
      }
      edge = following;
    }
    chains.push_back(std::move(chain));
  };
  for (std::size_t e = 0; e < next.size(); ++e)  // open chains first: they start where data starts
    if (next[e] != none && !hasPrevious[e]) follow(e);
  for (std::size_t e = 0; e < next.size(); ++e)
    if (next[e] != none) follow(e);
  return chains;
}

// The direction a chain heads in at its end (or comes from at its start), over its last few mm.
Point2 endDirection(const std::vector<Point2>& points, bool atEnd, float span) {
  const std::size_t n = points.size();
  const Point2 tip = atEnd ? points[n - 1] : points[0];
  Point2 other = tip;
  for (std::size_t k = 1; k < n; ++k) {
    other = atEnd ? points[n - 1 - k] : points[k];
    if ((other - tip).norm() >= span) break;
  }
  const Point2 d = atEnd ? Point2(tip - other) : Point2(other - tip);
  return d.norm() > 0 ? Point2(d.normalized()) : Point2(1, 0);
}

// The end tangents' length relative to the chord. 1 would follow a circular arc; what the heads
// cannot see is where two surfaces face each other (arm and flank, thigh and thigh), flatter than
// an arc, and 0.5 follows it best on the shipped bodies (chest, thigh and upper-arm girths from
// +8..+17 mm too large to within +-6 mm on both test rigs).
constexpr float bridgeTangentScale = 0.5f;
constexpr float chainEndTrimCells = 2;

void appendBridge(Contour& contour, const Point2& from, const Point2& dFrom, const Point2& to, const Point2& dTo, float step) {
  const float chord = (to - from).norm();
  const int pieces = std::max(1, int(std::ceil(chord / step)));
  const Point2 m0 = dFrom * (bridgeTangentScale * chord), m1 = dTo * (bridgeTangentScale * chord);
  for (int k = 1; k < pieces; ++k) {
    const float t = float(k) / float(pieces), t2 = t * t, t3 = t2 * t;
    contour.points.push_back((2 * t3 - 3 * t2 + 1) * from + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * to + (t3 - t2) * m1);
    contour.bridged.push_back(1);
  }
}

// Cuts `length` of arc off both ends of an open chain.
void trimEnds(std::vector<Point2>& points, float length) {
  auto cut = [&](auto first, auto last) {
    float walked = 0;
    auto it = first;
    while (std::next(it) != last && walked < length) {
      walked += (*std::next(it) - *it).norm();
      ++it;
    }
    return std::distance(first, it);
  };
  const auto front = cut(points.begin(), points.end());
  const auto back = cut(points.rbegin(), points.rend());
  if (front + back + 2 > std::ptrdiff_t(points.size())) return;
  points.erase(points.end() - back, points.end());
  points.erase(points.begin(), points.begin() + front);
}

}  // namespace

std::vector<Contour> traceZeroContours(const ScalarGrid& grid, float minArea, float maxBridge) {
  std::vector<Chain> chains = followChains(grid, linkCrossings(grid));
  // An open chain's last few mm lie where the kernel sees data on one side only, and curl
  // outward; bridging from there would carry the curl on.
  for (Chain& chain : chains)
    if (!chain.closed) trimEnds(chain.points, chainEndTrimCells * grid.cell);
  std::vector<Contour> contours;
  auto keep = [&](Contour&& contour) {
    removeRepeatedPoints(contour);  // a crossing at a grid node lands on two edges
    removeSelfCrossings(contour);
    if (contour.size() >= 3 && signedArea(contour.points) >= minArea) contours.push_back(std::move(contour));
  };

  // Open chains: join each end to the start that best continues it. The cost is the bridge's
  // length, doubled for every quarter turn it needs at either end, so a chain round a limb with its
  // inner side unseen closes on itself rather than on the limb beside it.
  std::vector<std::size_t> open;
  for (std::size_t c = 0; c < chains.size(); ++c) {
    if (chains[c].closed) {
      Contour contour;
      contour.points = std::move(chains[c].points);
      contour.bridged.assign(contour.points.size(), 0);
      keep(std::move(contour));
    } else if (perimeter(chains[c].points) - (chains[c].points.back() - chains[c].points.front()).norm() >= 4 * grid.cell) {
      open.push_back(c);  // shorter scraps are noise at the edge of the data
    }
  }
  const float span = 4 * grid.cell;
  struct Link {
    float cost;
    std::size_t from, to;
  };
  std::vector<Link> links;
  for (std::size_t a : open) {
    const Point2 end = chains[a].points.back(), dEnd = endDirection(chains[a].points, true, span);
    for (std::size_t b : open) {
      const Point2 start = chains[b].points.front(), dStart = endDirection(chains[b].points, false, span);
      const Point2 chord = start - end;
      const float length = chord.norm();
      if (length > maxBridge) continue;
      const Point2 direction = length > 0 ? Point2(chord / length) : dEnd;
      const float turn = (1 - dEnd.dot(direction)) + (1 - direction.dot(dStart));
      if (dEnd.x() * direction.y() - dEnd.y() * direction.x() < -0.5f) continue;  // would turn outward
      links.push_back({(length + grid.cell) * (1 + 2 * turn), a, b});
    }
  }
  std::ranges::sort(links, {}, &Link::cost);
  std::vector<std::size_t> successor(chains.size(), none), predecessor(chains.size(), none);
  // A chain that already goes most of the way round (a limb seen from all but one side) closes on
  // itself first: bridging it to a neighbour's chain would fuse two limbs.
  for (std::size_t c : open) {
    const std::vector<Point2>& points = chains[c].points;
    const float gap = (points.front() - points.back()).norm();
    if (gap <= maxBridge && gap < 0.3f * perimeter(points)) successor[c] = predecessor[c] = c;
  }
  for (const Link& link : links) {
    if (successor[link.from] != none || predecessor[link.to] != none) continue;
    successor[link.from] = link.to;
    predecessor[link.to] = link.from;
  }
  // Walk each sequence of linked chains from its head (then the rings that have none); a sequence
  // whose last chain found no start to turn to is closed on its own head.
  std::vector<std::uint8_t> used(chains.size(), 0);
  auto walk = [&](std::size_t head) {
    Contour contour;
    for (std::size_t c = head;;) {
      used[c] = 1;
      const Chain& chain = chains[c];
      contour.points.insert(contour.points.end(), chain.points.begin(), chain.points.end());
      contour.bridged.insert(contour.bridged.end(), chain.points.size(), 0);
      std::size_t following = successor[c];
      if (following == none && (chains[head].points.front() - chain.points.back()).norm() <= maxBridge) following = head;
      if (following == none) return;  // cannot close: dropped
      const Chain& after = chains[following];
      appendBridge(contour, chain.points.back(), endDirection(chain.points, true, span), after.points.front(),
                   endDirection(after.points, false, span), grid.cell);
      if (following == head) break;
      c = following;
    }
    keep(std::move(contour));
  };
  for (std::size_t c : open)
    if (!used[c] && predecessor[c] == none) walk(c);
  for (std::size_t c : open)
    if (!used[c]) walk(c);
  return contours;
}

}  // namespace scanstation::body
