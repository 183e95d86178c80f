// Sections of a fused cloud. Per plane: the points near it are pooled per grid cell (a scan
// has many points per cell), then each pooled point spreads its signed distance
// n . (x - p) to the grid nodes around it with a Gaussian weight -- the implicit surface of Hoppe
// et al. 1992 restricted to the plane -- and the zero crossings are traced. Where no point reached
// (under the arms, the inner thighs, dark hair or clothing) the contour is closed by a smooth
// bridge from where one stretch of data ends to where the next begins (see traceZeroContours);
// such stretches are flagged as bridged.

#include <algorithm>
#include <cmath>

#include "scanstation/body/surface_sections.hpp"
#include "zero_contours.hpp"

namespace scanstation::body {
namespace {

struct Pool {
  Eigen::Vector3f position{0, 0, 0};  // plane frame: u, v, height above the plane
  Eigen::Vector3f normal{0, 0, 0};
  float count = 0;
};

Point2 closestOnPolygon(const std::vector<Point2>& polygon, const Point2& q) {
  Point2 best = polygon[0];
  float bestDistance = 1e30f;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) {
    const Point2 a = polygon[i], ab = polygon[(i + 1) % n] - a;
    const float t = ab.squaredNorm() > 0 ? std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f) : 0.0f;
    const Point2 c = a + t * ab;
    if ((c - q).squaredNorm() < bestDistance) {
      bestDistance = (c - q).squaredNorm();
      best = c;
    }
  }
  return best;
}

// Moves `moved`'s bridged points that lie inside `other` just outside it; false if a measured
// point lies inside (then the two are layers of one surface, not neighbours).
bool pushBridgesOut(Contour& moved, const Contour& other) {
  for (std::size_t i = 0; i < moved.size(); ++i) {
    if (!contains(other.points, moved.points[i])) continue;
    if (!moved.bridged[i]) return false;
    const Point2 q = closestOnPolygon(other.points, moved.points[i]);
    const Point2 d = q - moved.points[i];
    moved.points[i] = q + (d.norm() > 0 ? Point2(d.normalized()) : Point2(0, 0)) * 1.0f;
  }
  return true;
}

// A body's sections are disjoint. Where two loops overlap, either a bridge of one bulged into
// its neighbour (under an arm, between the thighs) -- its bridged points are moved out -- or a
// loop lies on a bigger one with measured points: a second layer of the same surface (two
// heads' points a little apart) closed by bridging, which is dropped.
void separateOverlaps(std::vector<Contour>& contours) {
  std::ranges::sort(contours, [](const Contour& a, const Contour& b) { return signedArea(a.points) > signedArea(b.points); });
  std::vector<Contour> kept;
  for (Contour& c : contours) {
    bool layer = false;
    for (Contour& bigger : kept) {
      if (!bounds(bigger.points).overlaps(bounds(c.points))) continue;
      Contour trialSmall = c, trialBig = bigger;
      if (pushBridgesOut(trialSmall, bigger) && pushBridgesOut(trialBig, trialSmall)) {
        c = std::move(trialSmall);
        bigger = std::move(trialBig);
      } else {
        layer = true;
        break;
      }
    }
    if (!layer) kept.push_back(std::move(c));
  }
  contours = std::move(kept);
}

class CloudSections final : public SurfaceSections {
 public:
  CloudSections(const PointCloud& cloud, const CloudSectionOptions& options) : options_(options) {
    // Sorted by height, so a plane's points are found by two binary searches.
    std::vector<std::uint32_t> order(cloud.points.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::ranges::sort(order, [&](std::uint32_t a, std::uint32_t b) {
      return cloud.points[a].position.y() < cloud.points[b].position.y();
    });
    positions_.reserve(order.size());
    normals_.reserve(order.size());
    heights_.reserve(order.size());
    for (std::uint32_t i : order) {
      positions_.push_back(cloud.points[i].position);
      normals_.push_back(cloud.points[i].normal);
      heights_.push_back(cloud.points[i].position.y());
    }
    box_.min = box_.max = positions_.empty() ? Eigen::Vector3f::Zero() : positions_.front();
    for (const Eigen::Vector3f& p : positions_) {
      box_.min = box_.min.cwiseMin(p);
      box_.max = box_.max.cwiseMax(p);
    }
  }

  std::vector<Contour> section(const SectionPlane& plane, float reach) const override {
    const float tilt = std::sqrt(std::max(0.0f, 1.0f - plane.normal.y() * plane.normal.y()));
    const float halfRange = std::isfinite(reach) ? reach * tilt + options_.slabMm : std::numeric_limits<float>::infinity();
    const float slabRange = tilt < 1e-3f ? options_.slabMm : halfRange;
    const float lo = plane.origin.y() - slabRange, hi = plane.origin.y() + slabRange;
    const auto first = std::ranges::lower_bound(heights_, lo) - heights_.begin();
    const auto last = std::ranges::upper_bound(heights_, hi) - heights_.begin();

    // Pool the plane's points per cell.
    std::vector<std::pair<std::int64_t, Pool>> pooled;
    const float cell = options_.cellMm;
    const float reachSquared = std::isfinite(reach) ? reach * reach : std::numeric_limits<float>::infinity();
    std::vector<Eigen::Vector3f> local;
    std::vector<Eigen::Vector3f> localNormals;
    for (auto k = first; k < last; ++k) {
      const Eigen::Vector3f d = positions_[std::size_t(k)] - plane.origin;
      const float h = plane.normal.dot(d);
      if (std::abs(h) > options_.slabMm) continue;
      const Eigen::Vector3f q(plane.u.dot(d), plane.v.dot(d), h);
      if (q.x() * q.x() + q.y() * q.y() > reachSquared) continue;
      const Eigen::Vector3f& n = normals_[std::size_t(k)];
      local.push_back(q);
      localNormals.emplace_back(plane.u.dot(n), plane.v.dot(n), plane.normal.dot(n));
    }
    if (local.empty()) return {};
    Point2 lowCorner(local[0].x(), local[0].y()), highCorner = lowCorner;
    for (const Eigen::Vector3f& q : local) {
      lowCorner = lowCorner.cwiseMin(q.head<2>());
      highCorner = highCorner.cwiseMax(q.head<2>());
    }
    const float margin = options_.kernelMm + 3 * cell;
    lowCorner -= Point2(margin, margin);
    highCorner += Point2(margin, margin);
    const int width = int(std::ceil((highCorner.x() - lowCorner.x()) / cell)) + 1;
    const int height = int(std::ceil((highCorner.y() - lowCorner.y()) / cell)) + 1;

    std::vector<Pool> pools(std::size_t(width) * std::size_t(height));
    std::vector<std::uint32_t> used;
    for (std::size_t k = 0; k < local.size(); ++k) {
      const int i = int((local[k].x() - lowCorner.x()) / cell + 0.5f), j = int((local[k].y() - lowCorner.y()) / cell + 0.5f);
      const std::size_t at = std::size_t(j) * std::size_t(width) + std::size_t(i);
      Pool& pool = pools[at];
      if (pool.count == 0) used.push_back(std::uint32_t(at));
      pool.position += local[k];
      pool.normal += localNormals[k];
      pool.count += 1;
    }

    ScalarGrid grid;
    grid.reset(width, height, cell, lowCorner);
    std::vector<float> weights(grid.value.size(), 0.0f);
    const float sigmaSquared = 0.25f * options_.kernelMm * options_.kernelMm;
    const int spread = int(std::ceil(options_.kernelMm / cell));
    for (std::uint32_t at : used) {
      const Pool& pool = pools[at];
      const Eigen::Vector3f p = pool.position / pool.count;
      const float length = pool.normal.norm();
      if (length < 1e-3f * pool.count) continue;  // normals that cancel: no side to tell
      const Eigen::Vector3f n = pool.normal / length;
      // Surfaces facing up or down say little about where the section runs.
      const float sideways = n.x() * n.x() + n.y() * n.y() + 0.05f;
      const int ci = int(at % std::uint32_t(width)), cj = int(at / std::uint32_t(width));
      for (int j = std::max(0, cj - spread); j <= std::min(height - 1, cj + spread); ++j) {
        for (int i = std::max(0, ci - spread); i <= std::min(width - 1, ci + spread); ++i) {
          const Point2 node = grid.node(i, j);
          const Eigen::Vector3f d(node.x() - p.x(), node.y() - p.y(), -p.z());
          const float distanceSquared = d.squaredNorm();
          if (distanceSquared > options_.kernelMm * options_.kernelMm) continue;
          const float w = pool.count * sideways * std::exp(-distanceSquared / sigmaSquared);
          const std::size_t k = grid.index(i, j);
          grid.value[k] += w * n.dot(d);
          weights[k] += w;
        }
      }
    }
    for (std::size_t k = 0; k < grid.value.size(); ++k) {
      if (weights[k] > 1e-6f) {
        grid.value[k] /= weights[k];
        grid.known[k] = 1;
      }
    }
    std::vector<Contour> contours = traceZeroContours(grid, options_.minContourAreaMm2, options_.maxBridgeMm);
    separateOverlaps(contours);
    if (std::isfinite(reach)) {
      std::erase_if(contours, [&](const Contour& c) { return distanceToPolygon(c.points, Point2(0, 0)) > reach && !contains(c.points, Point2(0, 0)); });
    }
    return contours;
  }

  AxisAlignedBox bounds() const override { return box_; }
  float floorHeight() const override { return 0; }
  float topAbove(const Box2& xz) const override {
    for (std::size_t k = positions_.size(); k-- > 0;) {
      const Eigen::Vector3f& p = positions_[k];
      if (p.x() >= xz.min.x() && p.x() <= xz.max.x() && p.z() >= xz.min.y() && p.z() <= xz.max.y()) return p.y();
    }
    return box_.min.y();
  }
  bool measured() const override { return true; }

 private:
  CloudSectionOptions options_;
  std::vector<Eigen::Vector3f> positions_;
  std::vector<Eigen::Vector3f> normals_;
  std::vector<float> heights_;
  AxisAlignedBox box_;
};

}  // namespace

Result<std::unique_ptr<SurfaceSections>> cloudSections(const PointCloud& cloud, const CloudSectionOptions& options) {
  if (cloud.points.empty()) return fail(ErrorCode::InvalidInput, "the cloud is empty: no body to measure");
  if (!(options.cellMm > 0) || !(options.slabMm > 0) || !(options.kernelMm >= options.cellMm))
    return fail(ErrorCode::InvalidInput, "section options: cell and slab must be > 0 and the kernel at least one cell");
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const CloudPoint& p = cloud.points[i];
    if (!p.position.allFinite() || !p.normal.allFinite())
      return fail(ErrorCode::InvalidInput, "cloud point " + std::to_string(i) + " is not finite");
  }
  return std::make_unique<CloudSections>(cloud, options);
}

}  // namespace scanstation::body
