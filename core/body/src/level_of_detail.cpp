#include "scanstation/body/level_of_detail.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace scanstation::body {

Status LevelOfDetail::validate() const {
  if (!(sliceSpacingMm >= 1 && sliceSpacingMm <= 50))
    return fail(ErrorCode::InvalidInput, fmt::format("slice spacing {} mm is out of range: 1 to 50 mm", sliceSpacingMm));
  for (std::size_t p = 0; p < bodyPartCount; ++p) {
    const PartSampling& s = parts[p];
    const std::string_view name = partName(BodyPart(p));
    if (!(s.sectorDegrees >= 1 && s.sectorDegrees <= 90))
      return fail(ErrorCode::InvalidInput, fmt::format("{} sector angle {} degrees is out of range: 1 to 90", name, s.sectorDegrees));
    if (!(s.tolerance > 0 && s.tolerance < 1))
      return fail(ErrorCode::InvalidInput, fmt::format("{} tolerance {} is out of range: above 0 and below 1", name, s.tolerance));
  }
  if (!(maxDeviationMm > 0)) return fail(ErrorCode::InvalidInput, "the largest deviation from the surface must be above 0 mm");
  return {};
}

namespace {

float angleBetween(const Point2& a, const Point2& b) {
  return std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)));
}

float distanceToSegment(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 ab = b - a;
  const float t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f) : 0.0f;
  return (a + t * ab - p).norm();
}

// Samples the open run points[from .. to] (indices modulo n; `to` kept) round `centre`.
void sampleRun(const std::vector<Point2>& points, std::size_t from, std::size_t to, const Point2& centre, float phi,
               float tau, float maxDeviation, std::vector<std::uint32_t>& kept) {
  const std::size_t n = points.size();
  const std::size_t length = (to + n - from) % n == 0 ? n : (to + n - from) % n;
  std::size_t last = from;
  float previousAngle = 0;
  for (std::size_t step = 1; step < length; ++step) {
    const std::size_t j = (from + step) % n;
    const float angle = angleBetween(points[last] - centre, points[j] - centre);
    std::size_t chosen = n;  // none
    if (angle >= phi) {
      // Eq. 5-9: the point nearest the sector's edge; of two either side of it, the earlier.
      const std::size_t before = (j + n - 1) % n;
      const bool earlier = before != last && std::abs(1 - previousAngle / phi) <= std::abs(1 - angle / phi) &&
                           std::abs(1 - previousAngle / phi) < tau;
      chosen = earlier ? before : j;
    } else {
      // Would the chord to the next point leave any dropped point too far off?
      const std::size_t next = (j + 1) % n;
      for (std::size_t k = (last + 1) % n; k != next; k = (k + 1) % n)
        if (distanceToSegment(points[k], points[last], points[next]) > maxDeviation) {
          chosen = j;
          break;
        }
    }
    if (chosen != n) {
      kept.push_back(std::uint32_t(chosen));
      last = chosen;
      previousAngle = angleBetween(points[last] - centre, points[j] - centre);  // 0 when j itself was kept
    } else {
      previousAngle = angle;
    }
  }
  kept.push_back(std::uint32_t(to % n));
}

}  // namespace

std::vector<std::uint32_t> sampleContour(const Contour& contour, const PartSampling& sampling, float maxDeviation,
                                         const std::vector<std::uint32_t>& splits) {
  const std::vector<Point2>& points = contour.points;
  const float phi = sampling.sectorDegrees * 3.14159265f / 180;
  std::vector<std::uint32_t> bounds = splits.empty() ? std::vector<std::uint32_t>{0} : splits;
  std::ranges::sort(bounds);
  std::vector<std::uint32_t> kept;
  for (std::size_t b = 0; b < bounds.size(); ++b) {
    const std::size_t from = bounds[b], to = bounds[(b + 1) % bounds.size()];
    // The part's own centroid: the mean of its points (a part is an open run, not a polygon).
    Point2 centre(0, 0);
    std::size_t count = 0;
    for (std::size_t k = from;; k = (k + 1) % points.size()) {
      centre += points[k];
      ++count;
      if (k == to % points.size() && count > 1) break;
      if (count > points.size()) break;
    }
    centre /= float(count);
    if (bounds.size() == 1) centre = areaCentroid(points);
    sampleRun(points, from, to, centre, phi, sampling.tolerance, maxDeviation, kept);
  }
  // Each run ended with its end point, the next run's start; the last one ended on the first.
  std::ranges::rotate(kept, kept.end() - 1);
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  if (kept.size() > 1 && kept.front() == kept.back()) kept.pop_back();
  return kept;
}

}  // namespace scanstation::body
