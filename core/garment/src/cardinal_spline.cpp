#include "scanstation/garment/cardinal_spline.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>

namespace scanstation::garment {

using body::Point2;

namespace {

// The weights of P_{i-1}, P_i, P_{i+1}, P_{i+2} at parameter t of segment i: the Hermite basis
// with the cardinal tangents put in (thesis eq. 6-2's matrix times [t^3 t^2 t 1]). At t = 0 and
// t = 1 they are exactly (0, 1, 0, 0) and (0, 0, 1, 0), so the curve passes through the controls.
template <typename Real>
std::array<Real, 4> cardinalWeights(Real t, Real s) {
  const Real t2 = t * t, t3 = t2 * t;
  const Real h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  return {-s * h10, h00 - s * h11, h01 + s * h10, s * h11};
}

// The four controls segment i reads, phantoms standing in past the ends. Only these are read, so
// a segment's points do not change, to the bit, when a control it does not read moves.
std::array<Point2, 4> segmentControls(const std::vector<Point2>& c, std::size_t i) {
  const std::size_t n = c.size();
  const Point2 before = i > 0 ? c[i - 1] : Point2(2 * c[0] - c[1]);
  const Point2 after = i + 2 < n ? c[i + 2] : Point2(2 * c[n - 1] - c[n - 2]);
  return {before, c[i], c[i + 1], after};
}

// Where along a segment a point a fraction `along` of the segment's length from its start lies.
// On evenly spaced controls in a line the spline reaches fraction g(t) = 2s t + (3 - 6s) t^2 +
// (4s - 2) t^3 at parameter t, not t itself (it is slower near the controls), so placing the points
// at t = g^-1(along) lets a straight stroke be fitted exactly and keeps the points' placement from
// pulling a curved one off its shape. Found by bisection: g(0) = 0 and g(1) = 1.
double segmentParameter(double along, double s) {
  double low = 0, high = 1;
  for (int step = 0; step < 30; ++step) {
    const double t = (low + high) / 2;
    if ((((4 * s - 2) * t + (3 - 6 * s)) * t + 2 * s) * t < along)
      low = t;
    else
      high = t;
  }
  return (low + high) / 2;
}

// The fit's smoothing, per input point falling on a segment: with it the balance between following
// the points and keeping the controls' second differences small does not depend on how densely the
// pen sampled. Small, because it straightens a curved stroke's ends, where few points hold the end
// controls: at 0.02 a 600 mm quarter ellipse drawn with 2 mm of jitter is followed within about
// 0.8 mm end to end (0.05 lets its ends drift 1.1 mm; 0.005 leaves more of the jitter in).
constexpr double smoothingPerPoint = 0.02;
// A bound on the system's size, for a spacing far too fine for the stroke.
constexpr double maxControls = 100000;

}  // namespace

Point2 CardinalSpline::point(std::size_t segment, float t) const {
  const std::array<Point2, 4> q = segmentControls(controls, segment);
  const std::array<float, 4> w = cardinalWeights(t, (1 - tension) / 2);
  return w[0] * q[0] + w[1] * q[1] + w[2] * q[2] + w[3] * q[3];
}

std::vector<Point2> CardinalSpline::sample(float stepMm) const {
  if (segmentCount() == 0 || !(stepMm > 0)) return controls;
  const float s = (1 - tension) / 2;
  std::vector<Point2> out{controls[0]};
  for (std::size_t i = 0; i < segmentCount(); ++i) {
    const std::array<Point2, 4> q = segmentControls(controls, i);
    // The derivative is a quadratic Bezier curve with these three coefficients, so the curve never
    // moves faster than the largest of them: pieces of equal t that long are at most stepMm apart.
    const Point2 m0 = s * (q[2] - q[0]), m1 = s * (q[3] - q[1]);
    const float speed = std::max({m0.norm(), (3 * (q[2] - q[1]) - m0 - m1).norm(), m1.norm()});
    const auto pieces = std::max<std::size_t>(1, std::size_t(std::ceil(speed / stepMm)));
    for (std::size_t k = 1; k < pieces; ++k) out.push_back(point(i, float(k) / float(pieces)));
    out.push_back(controls[i + 1]);
  }
  return out;
}

Result<CardinalSpline> fitCardinalSpline(const std::vector<Point2>& points, float spacingMm, float tension) {
  if (!(spacingMm > 0) || !std::isfinite(spacingMm))
    return fail(ErrorCode::InvalidInput, fmt::format("a spline's control spacing must be a positive number of mm, not {}", spacingMm));
  if (!std::isfinite(tension)) return fail(ErrorCode::InvalidInput, "a spline's tension must be a finite number");
  for (std::size_t j = 0; j < points.size(); ++j)
    if (!points[j].allFinite()) return fail(ErrorCode::InvalidInput, fmt::format("point {} of the polyline to fit is not finite", j));
  if (std::ranges::all_of(points, [&](const Point2& p) { return p == points[0]; }))
    return fail(ErrorCode::InvalidInput, fmt::format("a spline needs at least two distinct points to fit, not {}", points.size()));

  // Each point's arc length, measured along the points thinned to spacingMm / 4 apart: jitter finer
  // than that (which the fit filters out anyway) would otherwise lengthen the stroke.
  const double thinning = spacingMm / 4.0;
  std::vector<double> along(points.size());
  double anchorAlong = 0;
  Eigen::Vector2d anchor = points[0].cast<double>();
  for (std::size_t j = 0; j < points.size(); ++j) {
    const double d = (points[j].cast<double>() - anchor).norm();
    along[j] = anchorAlong + d;
    if (d >= thinning) {
      anchorAlong = along[j];
      anchor = points[j].cast<double>();
    }
  }
  const double length = along.back();
  if (length < spacingMm / 2.0)
    return fail(ErrorCode::InvalidInput, fmt::format("the polyline to fit is {:.1f} mm long, under half the control spacing ({} mm)", length, spacingMm));
  if (length / spacingMm > maxControls)
    return fail(ErrorCode::InvalidInput, fmt::format("a control spacing of {} mm is too fine for a polyline {:.0f} mm long", spacingMm, length));

  const std::size_t n = std::max<std::size_t>(2, std::size_t(std::lround(length / spacingMm)) + 1), segments = n - 1;
  const double s = (1.0 - tension) / 2;
  // The normal equations, symmetric and banded: band[r][d] is entry (r + d, r). Each point touches
  // at most four neighbouring controls, so assembly is one pass over the points.
  std::vector<std::array<double, 4>> band(n, {0, 0, 0, 0});
  Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(Eigen::Index(n), 2);
  for (std::size_t j = 0; j < points.size(); ++j) {
    const double u = std::min(along[j] / length, 1.0) * double(segments);
    const std::size_t i = std::min(std::size_t(u), segments - 1);
    std::array<double, 4> w = cardinalWeights(segmentParameter(u - double(i), s), s);
    // Fold the phantoms (P_{-1} = 2 P_0 - P_1, P_n = 2 P_{n-1} - P_{n-2}) into the controls they reflect.
    if (i == 0) w = {0, w[1] + 2 * w[0], w[2] - w[0], w[3]};
    if (i + 2 == n) w = {w[0], w[1] - w[3], w[2] + 2 * w[3], 0};
    const std::size_t first = i == 0 ? 1 : 0, last = i + 2 == n ? 2 : 3;
    for (std::size_t a = first; a <= last; ++a) {
      rhs.row(Eigen::Index(i + a - 1)) += w[a] * points[j].cast<double>().transpose();
      for (std::size_t b = a; b <= last; ++b) band[i + a - 1][b - a] += w[a] * w[b];
    }
  }
  const double smoothing = smoothingPerPoint * double(points.size()) / double(segments);
  constexpr std::array<double, 3> secondDifference = {1, -2, 1};
  for (std::size_t r = 1; r + 1 < n; ++r)
    for (std::size_t a = 0; a < 3; ++a)
      for (std::size_t b = a; b < 3; ++b) band[r - 1 + a][b - a] += smoothing * secondDifference[a] * secondDifference[b];

  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(4 * n);
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t d = 0; d < 4 && r + d < n; ++d) entries.emplace_back(Eigen::Index(r + d), Eigen::Index(r), band[r][d]);
  Eigen::SparseMatrix<double> normal{Eigen::Index(n), Eigen::Index(n)};
  normal.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> solver(normal);
  if (solver.info() != Eigen::Success) return fail(ErrorCode::InvalidInput, "the spline fit's equations could not be solved");
  const Eigen::MatrixX2d solution = solver.solve(rhs);

  CardinalSpline spline{{}, tension};
  spline.controls.reserve(n);
  for (std::size_t r = 0; r < n; ++r) spline.controls.push_back(solution.row(Eigen::Index(r)).transpose().cast<float>());
  return spline;
}

}  // namespace scanstation::garment
