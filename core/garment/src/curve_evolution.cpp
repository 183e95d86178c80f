#include "scanstation/garment/curve_evolution.hpp"

#include <algorithm>
#include <cmath>

namespace scanstation::garment {

using body::Point2;

namespace {

// The most a hollow may bend at tension 0: a radius of 15 mm, a crease between two body parts.
constexpr float loosestCurvature = 1.0f / 15;

float cross(const Point2& a, const Point2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

std::vector<Point2> curveNormals(const Ring& ring) {
  const std::size_t n = ring.size();
  std::vector<Point2> normals(n, Point2::Zero());
  for (std::size_t i = 0; i < n && n >= 3; ++i) {
    const Point2 gradient = ring[(i + 1) % n] - ring[(i + n - 1) % n];
    const float length = gradient.norm();
    if (length > 0) normals[i] = Point2(gradient.y(), -gradient.x()) / length;
  }
  return normals;
}

std::vector<float> signedCurvatures(const Ring& ring) {
  const std::size_t n = ring.size();
  std::vector<float> k(n, 0.0f);
  for (std::size_t i = 0; i < n && n >= 3; ++i) {
    const Point2 v1 = ring[i] - ring[(i + n - 1) % n], v2 = ring[(i + 1) % n] - ring[i];
    const float l1 = v1.norm(), l2 = v2.norm();
    if (l1 <= 0 || l2 <= 0) continue;
    const float beta = std::acos(std::clamp(v1.dot(v2) / (l1 * l2), -1.0f, 1.0f));
    const float magnitude = 2 * std::sin(beta / 2) / std::sqrt(l1 * l2);
    k[i] = cross(v1, v2) >= 0 ? magnitude : -magnitude;
  }
  return k;
}

float curveEnergy(const std::vector<float>& curvatures) {
  float e = 0;
  for (float k : curvatures) e += k * k;
  return e;
}

float ShapeTension::curvatureThreshold() const { return (1 - std::clamp(tension, 0.0f, 1.0f)) * loosestCurvature; }

Ring fillHollows(Ring ring, const ShapeTension& tension) {
  const float threshold = tension.curvatureThreshold();
  const float energyAllowed = float(ring.size()) * threshold * threshold;
  const std::size_t n = ring.size();
  if (n < 3) return ring;
  for (int step = 0; step < tension.maxSteps; ++step) {
    const std::vector<float> k = signedCurvatures(ring);
    float hollowEnergy = 0;
    bool interested = false;
    for (float ki : k)
      if (ki < 0) {
        hollowEnergy += ki * ki;
        interested = interested || ki < -threshold;
      }
    if (!interested || (threshold > 0 && hollowEnergy <= energyAllowed)) break;
    // Half way to its neighbours' midpoint: outward for a concave point, and never overshooting
    // flat, so the motion (speed in proportion to the curvature) is stable and never turns inward.
    Ring next = ring;
    for (std::size_t i = 0; i < n; ++i)
      if (k[i] < -threshold) next[i] += 0.5f * (0.5f * (ring[(i + n - 1) % n] + ring[(i + 1) % n]) - ring[i]);
    ring = std::move(next);
  }
  return ring;
}

Ring growRing(Ring ring, const std::function<float(const Point2&, const Point2&)>& distance, float stepMm) {
  const std::vector<Point2> normals = curveNormals(ring);
  std::vector<float> remaining(ring.size());
  float longest = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    remaining[i] = std::max(0.0f, distance(ring[i], normals[i]));
    longest = std::max(longest, remaining[i]);
  }
  const int steps = int(std::ceil(longest / stepMm));
  for (int s = 0; s < steps; ++s) {
    const std::vector<Point2> now = s == 0 ? normals : curveNormals(ring);
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const float move = std::min(remaining[i], stepMm);
      ring[i] += move * now[i];
      remaining[i] -= move;
    }
  }
  return ring;
}

}  // namespace scanstation::garment
