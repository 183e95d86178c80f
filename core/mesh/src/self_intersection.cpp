#include "scanstation/mesh/self_intersection.hpp"

// Broad phase: a uniform grid of cells about one triangle across, stored sparsely as sorted
// (cell, triangle) entries, so memory follows the surface rather than the bounding volume. A pair
// is tested only in the cell holding the lowest corner of the overlap of the two bounding boxes,
// so no pair is tested twice and no set of tested pairs is needed.
//
// Narrow phase: the interval test of Möller (1997) in double precision, with the cases where
// triangles share corners decided apart, because there the generic test always sees them touch.

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>

namespace scanstation {
namespace {

using Eigen::Vector3d;
using Triangle = std::array<std::uint32_t, 3>;

// --- narrow phase ------------------------------------------------------------------------

struct Corners {
  std::array<Vector3d, 3> p;
};

// 2D helpers for coplanar cases, in the plane's projection that drops the normal's largest axis.
struct Point2 {
  double x, y;
};

double cross2(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

struct Projection {
  int u, v;  // the two kept axes
  explicit Projection(const Vector3d& normal) {
    int drop = 0;
    normal.cwiseAbs().maxCoeff(&drop);
    u = (drop + 1) % 3;
    v = (drop + 2) % 3;
  }
  Point2 operator()(const Vector3d& p) const { return {p[u], p[v]}; }
};

bool onSegment(const Point2& a, const Point2& b, const Point2& p) {  // p collinear with ab
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

bool segmentsTouch(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double d1 = cross2(c, d, a), d2 = cross2(c, d, b), d3 = cross2(a, b, c), d4 = cross2(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && onSegment(c, d, a)) || (d2 == 0 && onSegment(c, d, b)) || (d3 == 0 && onSegment(a, b, c)) ||
         (d4 == 0 && onSegment(a, b, d));
}

bool insideTriangle(const Point2& p, const std::array<Point2, 3>& t) {  // closed triangle
  const double s0 = cross2(t[0], t[1], p), s1 = cross2(t[1], t[2], p), s2 = cross2(t[2], t[0], p);
  return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

bool coplanarTrianglesTouch(const Corners& a, const Corners& b, const Vector3d& normal) {
  const Projection project(normal);
  std::array<Point2, 3> pa, pb;
  for (int i = 0; i < 3; ++i) pa[i] = project(a.p[i]), pb[i] = project(b.p[i]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (segmentsTouch(pa[i], pa[(i + 1) % 3], pb[j], pb[(j + 1) % 3])) return true;
  return insideTriangle(pa[0], pb) || insideTriangle(pb[0], pa);
}

// Where a triangle meets the line of the two planes, as an interval of positions along
// `direction`; `d` are its corners' signed distances from the other triangle's plane.
std::array<double, 2> intervalOnLine(const Corners& t, const std::array<double, 3>& d, const Vector3d& direction) {
  double lo = INFINITY, hi = -INFINITY;
  const auto include = [&](double s) { lo = std::min(lo, s), hi = std::max(hi, s); };
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const double si = direction.dot(t.p[i]), sj = direction.dot(t.p[j]);
    if (d[i] == 0) include(si);
    if ((d[i] < 0 && d[j] > 0) || (d[i] > 0 && d[j] < 0)) include(si + (sj - si) * d[i] / (d[i] - d[j]));
  }
  return {lo, hi};
}

// Signed distances (times |normal|) of t's corners from the plane (origin, normal).
std::array<double, 3> planeDistances(const Corners& t, const Vector3d& origin, const Vector3d& normal) {
  std::array<double, 3> d;
  for (int i = 0; i < 3; ++i) d[i] = normal.dot(t.p[i] - origin);
  return d;
}

bool allOneSide(const std::array<double, 3>& d) {
  return (d[0] > 0 && d[1] > 0 && d[2] > 0) || (d[0] < 0 && d[1] < 0 && d[2] < 0);
}

bool allWithin(const std::array<double, 3>& d, double limit) {
  return std::abs(d[0]) <= limit && std::abs(d[1]) <= limit && std::abs(d[2]) <= limit;
}

// Triangles with no corner in common: Möller's interval overlap; touching counts. A triangle
// within `tolerance` of the other's plane is taken as lying in it (the 2D test); otherwise the
// signs are used as computed. Snapping only some corners onto the plane would be wrong: with
// nearly parallel planes the snapped corners are not on the planes' common line, and their
// positions along it are meaningless (two halves of a nearly flat quad, split, then "overlap").
bool disjointTrianglesIntersect(const Corners& a, const Corners& b, double tolerance) {
  const Vector3d nb = (b.p[1] - b.p[0]).cross(b.p[2] - b.p[0]);
  const auto da = planeDistances(a, b.p[0], nb);
  if (allOneSide(da)) return false;
  const Vector3d na = (a.p[1] - a.p[0]).cross(a.p[2] - a.p[0]);
  const auto db = planeDistances(b, a.p[0], na);
  if (allOneSide(db)) return false;
  if (allWithin(da, tolerance * nb.norm())) return coplanarTrianglesTouch(a, b, nb);
  if (allWithin(db, tolerance * na.norm())) return coplanarTrianglesTouch(a, b, na);
  const Vector3d line = na.cross(nb);
  const auto ia = intervalOnLine(a, da, line), ib = intervalOnLine(b, db, line);
  return std::max(ia[0], ib[0]) <= std::min(ia[1], ib[1]);
}

// Triangles sharing the edge pq, with third corners a and b: they intersect only when folded
// onto each other, b in a's plane and on a's side of pq (then the interiors overlap next to pq).
bool foldedOntoEachOther(const Vector3d& p, const Vector3d& q, const Vector3d& a, const Vector3d& b, double tolerance) {
  const Vector3d edge = q - p;
  const Vector3d na = edge.cross(a - p), nb = edge.cross(b - p);
  return std::abs(na.dot(b - p)) <= tolerance * na.norm() && na.dot(nb) > 0;
}

// Triangles (s, a1, a2) and (s, b1, b2) sharing only corner s: do they meet anywhere else?
bool meetBeyondSharedCorner(const Vector3d& s, const Vector3d& a1, const Vector3d& a2, const Vector3d& b1,
                            const Vector3d& b2, double tolerance) {
  const Vector3d na = (a1 - s).cross(a2 - s), nb = (b1 - s).cross(b2 - s);
  const double b1a = na.dot(b1 - s), b2a = na.dot(b2 - s);  // b's corners against a's plane
  const double snap = tolerance * na.norm();
  if (std::abs(b1a) <= snap && std::abs(b2a) <= snap) {
    // One plane: convex wedges at s, so the interiors overlap exactly when the wedges do near s,
    // i.e. when an edge ray of one lies strictly inside the other (or both wedges coincide).
    const Projection project(na);
    const auto ray = [&](const Vector3d& x) {
      return Point2{x[project.u] - s[project.u], x[project.v] - s[project.v]};
    };
    std::array<Point2, 2> wa{ray(a1), ray(a2)}, wb{ray(b1), ray(b2)};
    const Point2 o{0, 0};
    if (cross2(o, wa[0], wa[1]) < 0) std::swap(wa[0], wa[1]);
    if (cross2(o, wb[0], wb[1]) < 0) std::swap(wb[0], wb[1]);
    const auto inside = [&](const Point2& x, const std::array<Point2, 2>& w) {
      return cross2(o, w[0], x) > 0 && cross2(o, x, w[1]) > 0;
    };
    const auto sameRay = [&](const Point2& x, const Point2& y) {
      return cross2(o, x, y) == 0 && x.x * y.x + x.y * y.y > 0;
    };
    return inside(wb[0], wa) || inside(wb[1], wa) || inside(wa[0], wb) || inside(wa[1], wb) ||
           (sameRay(wa[0], wb[0]) && sameRay(wa[1], wb[1]));
  }
  if (b1a * b2a > 0) return false;  // b off a's plane but at s
  const double a1b = nb.dot(a1 - s), a2b = nb.dot(a2 - s);
  if (a1b * a2b > 0) return false;
  if (a1b == a2b) return false;  // both zero: a lies in b's plane, yet b not in a's, only by rounding
  // Each meets the other's plane in a segment from s along the planes' common line; they share
  // more than s when the two segments leave s in the same direction.
  const Vector3d qa = a1 + (a2 - a1) * (a1b / (a1b - a2b));
  const Vector3d qb = b1 + (b2 - b1) * (b1a / (b1a - b2a));
  return (qa - s).dot(qb - s) > 0;
}

bool intersect(const TriangleMesh& mesh, const Triangle& ta, const Triangle& tb, double tolerance) {
  const auto at = [&](std::uint32_t v) -> Vector3d { return mesh.vertices[v].cast<double>(); };
  // Which corners of b are corners of a.
  int shared = 0;
  std::array<int, 3> inA{-1, -1, -1};
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      if (tb[j] == ta[i]) inA[j] = i, ++shared;
  if (shared == 3) return true;  // the same triangle twice
  if (shared == 2) {
    int bFree = 0;
    while (inA[bFree] >= 0) ++bFree;
    const std::uint32_t p = tb[(bFree + 1) % 3], q = tb[(bFree + 2) % 3];
    std::uint32_t aFree = ta[0];
    for (auto v : ta)
      if (v != p && v != q) aFree = v;
    return foldedOntoEachOther(at(p), at(q), at(aFree), at(tb[bFree]), tolerance);
  }
  if (shared == 1) {
    int bs = 0;
    while (inA[bs] < 0) ++bs;
    const int as = inA[bs];
    return meetBeyondSharedCorner(at(ta[as]), at(ta[(as + 1) % 3]), at(ta[(as + 2) % 3]), at(tb[(bs + 1) % 3]),
                                  at(tb[(bs + 2) % 3]), tolerance);
  }
  return disjointTrianglesIntersect({at(ta[0]), at(ta[1]), at(ta[2])}, {at(tb[0]), at(tb[1]), at(tb[2])}, tolerance);
}

// --- broad phase -------------------------------------------------------------------------

struct Box {
  Eigen::Vector3f min, max;
};

struct Entry {
  std::uint64_t cell;
  std::uint32_t slot;  // index into the candidate triangles
  bool operator<(const Entry& o) const { return cell != o.cell ? cell < o.cell : slot < o.slot; }
};

constexpr int kCellBits = 21;  // per axis, so that a cell key fits 64 bits
constexpr std::int64_t kMaxCellsPerAxis = std::int64_t{1} << kCellBits;

struct Grid {
  Eigen::Vector3f origin;
  float inverseSize;
  std::array<std::int64_t, 3> cell(const Eigen::Vector3f& p) const {
    std::array<std::int64_t, 3> c;
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp<std::int64_t>(static_cast<std::int64_t>((p[k] - origin[k]) * inverseSize), 0,
                                      kMaxCellsPerAxis - 1);
    return c;
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>(x) | static_cast<std::uint64_t>(y) << kCellBits |
           static_cast<std::uint64_t>(z) << (2 * kCellBits);
  }
  std::size_t cellsCovered(const Box& b) const {
    const auto lo = cell(b.min), hi = cell(b.max);
    return static_cast<std::size_t>((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1));
  }
};

}  // namespace

std::vector<SelfIntersection> findSelfIntersections(const TriangleMesh& mesh, std::size_t limit) {
  std::vector<SelfIntersection> found;
  if (limit == 0) return found;

  // Candidates: the non-degenerate triangles, with their bounding boxes.
  std::vector<std::uint32_t> faces;
  std::vector<Box> boxes;
  faces.reserve(mesh.triangles.size());
  boxes.reserve(mesh.triangles.size());
  float coordinateMagnitude = 0;
  double extentSum = 0;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    if (t[0] >= mesh.vertices.size() || t[1] >= mesh.vertices.size() || t[2] >= mesh.vertices.size()) continue;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    if ((b - a).cross(c - a).squaredNorm() == 0) continue;
    Box box{mesh.vertices[t[0]], mesh.vertices[t[0]]};
    for (auto v : t) {
      box.min = box.min.cwiseMin(mesh.vertices[v]);
      box.max = box.max.cwiseMax(mesh.vertices[v]);
      coordinateMagnitude = std::max(coordinateMagnitude, mesh.vertices[v].cwiseAbs().maxCoeff());
    }
    faces.push_back(f);
    boxes.push_back(box);
    extentSum += (box.max - box.min).maxCoeff();
  }
  if (faces.size() < 2) return found;
  // "On a plane" and "touching" up to the rounding of the float corners.
  const double tolerance = 4.0 * FLT_EPSILON * coordinateMagnitude;

  Box all = boxes.front();
  for (const auto& b : boxes) all.min = all.min.cwiseMin(b.min), all.max = all.max.cwiseMax(b.max);
  // Cells about one mean triangle across; coarser where a few huge triangles would cover too
  // many cells (or the key would overflow).
  float size = static_cast<float>(extentSum / static_cast<double>(faces.size()));
  size = std::max({size, (all.max - all.min).maxCoeff() / static_cast<float>(kMaxCellsPerAxis) / 2, FLT_MIN});
  Grid grid{all.min, 1.0f / size};
  std::size_t covered = 0;
  for (;;) {
    covered = 0;
    for (const auto& b : boxes) covered += grid.cellsCovered(b);
    if (covered <= 8 * faces.size()) break;
    grid.inverseSize *= 0.5f;
  }

  std::vector<Entry> entries;
  entries.reserve(covered);  // growing it instead costs a third of the time
  for (std::uint32_t s = 0; s < faces.size(); ++s) {
    const auto lo = grid.cell(boxes[s].min), hi = grid.cell(boxes[s].max);
    for (auto z = lo[2]; z <= hi[2]; ++z)
      for (auto y = lo[1]; y <= hi[1]; ++y)
        for (auto x = lo[0]; x <= hi[0]; ++x) entries.push_back({Grid::key(x, y, z), s});
  }
  std::sort(entries.begin(), entries.end());

  // Tests the pairs of one cell's run of entries; false once `limit` pairs are found.
  const auto testCell = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Box& bi = boxes[entries[i].slot];
      for (std::size_t j = i + 1; j < end; ++j) {
        const Box& bj = boxes[entries[j].slot];
        if ((bi.max.array() < bj.min.array()).any() || (bj.max.array() < bi.min.array()).any()) continue;
        const auto owner = grid.cell(bi.min.cwiseMax(bj.min));
        if (Grid::key(owner[0], owner[1], owner[2]) != entries[begin].cell) continue;
        const std::uint32_t fa = faces[entries[i].slot], fb = faces[entries[j].slot];
        if (!intersect(mesh, mesh.triangles[fa], mesh.triangles[fb], tolerance)) continue;
        found.push_back({std::min(fa, fb), std::max(fa, fb)});
        if (found.size() >= limit) return false;
      }
    }
    return true;
  };
  for (std::size_t begin = 0, end = 0; begin < entries.size(); begin = end) {
    end = begin + 1;
    while (end < entries.size() && entries[end].cell == entries[begin].cell) ++end;
    if (!testCell(begin, end)) break;
  }
  std::sort(found.begin(), found.end(), [](const SelfIntersection& a, const SelfIntersection& b) {
    return a.faceA != b.faceA ? a.faceA < b.faceA : a.faceB < b.faceB;
  });
  return found;
}

}  // namespace scanstation
