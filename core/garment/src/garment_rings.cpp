#include "garment_rings.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace scanstation::garment {

using body::Point2;

namespace {

constexpr float maxArcStep = std::numbers::pi_v<float> / 18;  // 10 degrees per point round a corner

Point2 outwardNormal(const Point2& from, const Point2& to) {  // of a counter-clockwise ring's edge
  const Point2 e = (to - from).normalized();
  return {e.y(), -e.x()};
}

Point2 centroidOf(const Ring& ring) { return body::areaCentroid(ring); }

std::pair<float, float> extent(const Ring& ring, const Point2& d) {
  float lo = 1e30f, hi = -1e30f;
  for (const Point2& p : ring) {
    lo = std::min(lo, p.dot(d));
    hi = std::max(hi, p.dot(d));
  }
  return {lo, hi};
}

// The part of a convex ring on the side p.d >= limit (Sutherland-Hodgman against one line).
Ring clipBelow(const Ring& ring, const Point2& d, float limit) {
  Ring out;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Point2 &a = ring[i], &b = ring[(i + 1) % ring.size()];
    const float da = a.dot(d) - limit, db = b.dot(d) - limit;
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (da / (da - db)) * (b - a));
  }
  return out;
}

void translate(Ring& ring, const Point2& by) {
  for (Point2& p : ring) p += by;
}

}  // namespace

Ring resampleRing(const Ring& ring, float edgeMm) {
  const float length = body::perimeter(ring);
  if (ring.size() < 3 || length <= 0) return {};
  const std::size_t n = std::max<std::size_t>(12, std::size_t(std::ceil(length / edgeMm)));
  Ring out;
  out.reserve(n);
  const float step = length / float(n);
  float walked = 0, next = 0;
  for (std::size_t i = 0; i < ring.size() && out.size() < n; ++i) {
    const Point2 &a = ring[i], &b = ring[(i + 1) % ring.size()];
    const float segment = (b - a).norm();
    while (next <= walked + segment && out.size() < n) {
      out.push_back(segment > 0 ? Point2(a + ((next - walked) / segment) * (b - a)) : a);
      next += step;
    }
    walked += segment;
  }
  return out;
}

Ring offsetHull(const std::vector<Point2>& points, float ease, float edgeMm) {
  const Ring hull = body::convexHull(points);
  if (hull.size() < 3 || body::signedArea(hull) <= 0) return {};
  Ring grown;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point2 &prev = hull[(i + hull.size() - 1) % hull.size()], &at = hull[i], &next = hull[(i + 1) % hull.size()];
    const Point2 n1 = outwardNormal(prev, at), n2 = outwardNormal(at, next);
    const float turn = std::atan2(n1.x() * n2.y() - n1.y() * n2.x(), n1.dot(n2));  // counter-clockwise, >= 0 on a hull
    const int steps = std::max(1, int(std::ceil(std::max(turn, 0.0f) / maxArcStep)));
    for (int s = 0; s <= steps; ++s) {
      const float a = std::max(turn, 0.0f) * float(s) / float(steps);
      const Point2 n(n1.x() * std::cos(a) - n1.y() * std::sin(a), n1.x() * std::sin(a) + n1.y() * std::cos(a));
      grown.push_back(at + ease * n);
    }
  }
  return resampleRing(grown, edgeMm);
}

bool ringsOverlap(const Ring& a, const Ring& b, float gap) {
  // Separating axes of two convex polygons: their edges' normals.
  for (const Ring* ring : {&a, &b})
    for (std::size_t i = 0; i < ring->size(); ++i) {
      const Point2 d = outwardNormal((*ring)[i], (*ring)[(i + 1) % ring->size()]);
      const auto [aLo, aHi] = extent(a, d);
      const auto [bLo, bHi] = extent(b, d);
      if (aHi + gap <= bLo || bHi + gap <= aLo) return false;
    }
  return true;
}

void separateFrom(RingAround mover, RingAround fixed, float maxShift, float gap, float clearance, float edgeMm) {
  if (!ringsOverlap(mover.ring, fixed.ring, gap)) return;
  const Point2 d = (centroidOf(mover.body) - centroidOf(fixed.body)).normalized();
  const float overlap = extent(fixed.ring, d).second + gap - extent(mover.ring, d).first;
  const float shift = std::clamp(overlap, 0.0f, maxShift);
  translate(mover.ring, shift * d);
  if (overlap <= shift) return;
  // The cut: as near the fixed ring's side as the mover's body allows, and never into either body.
  const float fixedBody = extent(fixed.body, d).second, moverBody = extent(mover.body, d).first;
  float line = std::min(extent(fixed.ring, d).second + gap, moverBody - clearance);
  if (line - gap < fixedBody + clearance) line = 0.5f * (fixedBody + moverBody + gap);
  mover.ring = resampleRing(clipBelow(mover.ring, d, line), edgeMm);
  if (extent(fixed.ring, d).second > line - gap) fixed.ring = resampleRing(clipBelow(fixed.ring, -d, -(line - gap)), edgeMm);
}

void separateMutually(RingAround a, RingAround b, float maxShift, float gap, float edgeMm) {
  if (!ringsOverlap(a.ring, b.ring, gap)) return;
  const Point2 d = (centroidOf(b.body) - centroidOf(a.body)).normalized();
  const float overlap = extent(a.ring, d).second + gap - extent(b.ring, d).first;
  const float shift = std::clamp(0.5f * overlap, 0.0f, maxShift);
  translate(a.ring, -shift * d);
  translate(b.ring, shift * d);
  if (0.5f * overlap <= shift) return;
  const float middle = 0.5f * (extent(a.body, d).second + extent(b.body, d).first);
  a.ring = resampleRing(clipBelow(a.ring, -d, -(middle - 0.5f * gap)), edgeMm);
  b.ring = resampleRing(clipBelow(b.ring, d, middle + 0.5f * gap), edgeMm);
}

}  // namespace scanstation::garment
