#include "scanstation/body/section.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <unordered_map>
#include <utility>

namespace scanstation::body {

SectionPlane SectionPlane::horizontal(float y) {
  SectionPlane plane;
  plane.origin = {0, y, 0};
  return plane;
}

SectionPlane SectionPlane::through(const Eigen::Vector3f& origin, const Eigen::Vector3f& normal) {
  SectionPlane plane;
  plane.origin = origin;
  plane.normal = normal.normalized();
  // u: the world Z direction made perpendicular to the normal (X where the normal is along Z), so
  // a plane tilted a little from horizontal keeps nearly the horizontal plane's frame.
  Eigen::Vector3f seed = std::abs(plane.normal.z()) < 0.9f ? Eigen::Vector3f(0, 0, 1) : Eigen::Vector3f(1, 0, 0);
  plane.u = (seed - plane.normal * plane.normal.dot(seed)).normalized();
  plane.v = plane.normal.cross(plane.u);
  return plane;
}

Point2 SectionPlane::project(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f d = p - origin;
  return {u.dot(d), v.dot(d)};
}

Eigen::Vector3f SectionPlane::toWorld(const Point2& q) const { return origin + u * q.x() + v * q.y(); }

bool Contour::anyBridged() const { return std::ranges::any_of(bridged, [](std::uint8_t b) { return b != 0; }); }

float Contour::bridgedFraction() const {
  if (bridged.empty()) return 0;
  return float(std::ranges::count_if(bridged, [](std::uint8_t b) { return b != 0; })) / float(bridged.size());
}

void removeRepeatedPoints(Contour& contour, float epsilon) {
  std::size_t kept = 0;
  const float limit = epsilon * epsilon;
  for (std::size_t i = 0; i < contour.points.size(); ++i) {
    if (kept > 0 && (contour.points[i] - contour.points[kept - 1]).squaredNorm() <= limit) continue;
    contour.points[kept] = contour.points[i];
    contour.bridged[kept] = contour.bridged[i];
    ++kept;
  }
  while (kept > 1 && (contour.points[kept - 1] - contour.points[0]).squaredNorm() <= limit) --kept;
  contour.points.resize(kept);
  contour.bridged.resize(kept);
}

namespace {
float cross(const Point2& a, const Point2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Whether segments p0p1 and q0q1 cross at a point inside both.
bool segmentsCross(const Point2& p0, const Point2& p1, const Point2& q0, const Point2& q1) {
  const float d1 = cross(p1 - p0, q0 - p0), d2 = cross(p1 - p0, q1 - p0);
  const float d3 = cross(q1 - q0, p0 - q0), d4 = cross(q1 - q0, p1 - q0);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// The first crossing (i < j) between a segment touching a bridged point and any other segment
// not next to it; segments are found through a hash of the cells their bounds cover.
std::optional<std::pair<std::size_t, std::size_t>> firstCrossing(const Contour& contour) {
  const std::size_t n = contour.size();
  constexpr float cell = 8;
  auto key = [](int cx, int cy) { return (std::int64_t(cx) << 32) ^ std::uint32_t(cy); };
  auto cellsOf = [&](std::size_t i, auto&& visit) {
    const Point2 &a = contour.points[i], &b = contour.points[(i + 1) % n];
    const int x0 = int(std::floor(std::min(a.x(), b.x()) / cell)), x1 = int(std::floor(std::max(a.x(), b.x()) / cell));
    const int y0 = int(std::floor(std::min(a.y(), b.y()) / cell)), y1 = int(std::floor(std::max(a.y(), b.y()) / cell));
    for (int cx = x0; cx <= x1; ++cx)
      for (int cy = y0; cy <= y1; ++cy) visit(key(cx, cy));
  };
  std::unordered_map<std::int64_t, std::vector<std::size_t>> grid;
  for (std::size_t i = 0; i < n; ++i) cellsOf(i, [&](std::int64_t k) { grid[k].push_back(i); });
  std::optional<std::pair<std::size_t, std::size_t>> first;
  for (std::size_t i = 0; i < n; ++i) {
    if (!contour.bridged[i] && !contour.bridged[(i + 1) % n]) continue;
    cellsOf(i, [&](std::int64_t k) {
      for (std::size_t j : grid[k]) {
        if (j == i || (j + 1) % n == i || (i + 1) % n == j) continue;
        if (!segmentsCross(contour.points[i], contour.points[(i + 1) % n], contour.points[j], contour.points[(j + 1) % n])) continue;
        const std::pair<std::size_t, std::size_t> found{std::min(i, j), std::max(i, j)};
        if (!first || found < *first) first = found;
      }
    });
  }
  return first;
}

Contour slice(const Contour& contour, std::size_t from, std::size_t to) {  // points from..to, inclusive
  Contour part;
  for (std::size_t k = from; k <= to; ++k) {
    part.points.push_back(contour.points[k]);
    part.bridged.push_back(contour.bridged[k]);
  }
  return part;
}
}  // namespace

void removeSelfCrossings(Contour& contour) {
  // Each cut removes at least one point, so this ends; a bridged contour rarely needs more than one.
  while (contour.size() >= 4) {
    const auto crossing = firstCrossing(contour);
    if (!crossing) return;
    const auto [i, j] = *crossing;
    // The loop i+1..j, and the loop j+1..i round the end: both close across the crossing.
    Contour inner = slice(contour, i + 1, j);
    Contour outer = slice(contour, j + 1, contour.size() - 1);
    const Contour head = slice(contour, 0, i);
    outer.points.insert(outer.points.end(), head.points.begin(), head.points.end());
    outer.bridged.insert(outer.bridged.end(), head.bridged.begin(), head.bridged.end());
    contour = signedArea(inner.points) > signedArea(outer.points) ? std::move(inner) : std::move(outer);
  }
}

float signedArea(const std::vector<Point2>& polygon) {
  double twice = 0;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) twice += cross(polygon[i], polygon[(i + 1) % n]);
  return float(twice / 2);
}

float perimeter(const std::vector<Point2>& polygon) {
  double length = 0;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) length += (polygon[(i + 1) % n] - polygon[i]).norm();
  return float(length);
}

Point2 areaCentroid(const std::vector<Point2>& polygon) {
  if (polygon.empty()) return {0, 0};
  // Relative to the first point, so big coordinates lose no precision.
  const Point2 base = polygon[0];
  double area = 0, cx = 0, cy = 0;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) {
    const Point2 a = polygon[i] - base, b = polygon[(i + 1) % n] - base;
    const double c = cross(a, b);
    area += c;
    cx += (a.x() + b.x()) * c;
    cy += (a.y() + b.y()) * c;
  }
  if (std::abs(area) < 1e-9) {
    Point2 mean{0, 0};
    for (const Point2& p : polygon) mean += p;
    return mean / float(polygon.size());
  }
  return base + Point2(float(cx / (3 * area)), float(cy / (3 * area)));
}

std::vector<Point2> convexHull(std::vector<Point2> points) {
  std::ranges::sort(points, [](const Point2& a, const Point2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (points.size() < 3) return points;
  std::vector<Point2> hull(2 * points.size());
  std::size_t k = 0;
  for (const Point2& p : points) {  // lower hull
    while (k >= 2 && cross(hull[k - 1] - hull[k - 2], p - hull[k - 2]) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

float tapeLength(const std::vector<Point2>& polygon) { return perimeter(convexHull(polygon)); }

bool contains(const std::vector<Point2>& polygon, const Point2& q) {
  bool inside = false;
  for (std::size_t i = 0, n = polygon.size(), j = n - 1; i < n; j = i++) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

float distanceToPolygon(const std::vector<Point2>& polygon, const Point2& q) {
  float best = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) {
    const Point2 a = polygon[i], ab = polygon[(i + 1) % n] - a;
    const float t = std::clamp(ab.squaredNorm() > 0 ? (q - a).dot(ab) / ab.squaredNorm() : 0.0f, 0.0f, 1.0f);
    best = std::min(best, (a + t * ab - q).squaredNorm());
  }
  return std::sqrt(best);
}

bool Box2::overlaps(const Box2& other, float margin) const {
  return min.x() <= other.max.x() + margin && other.min.x() <= max.x() + margin && min.y() <= other.max.y() + margin &&
         other.min.y() <= max.y() + margin;
}

Box2 bounds(const std::vector<Point2>& polygon) {
  Box2 box;
  if (polygon.empty()) return box;
  box.min = box.max = polygon[0];
  for (const Point2& p : polygon) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

}  // namespace scanstation::body
