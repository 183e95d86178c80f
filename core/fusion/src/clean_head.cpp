#include "scanstation/fusion/clean_head.hpp"

#include <cmath>

namespace scanstation {

HeadCleaningReport cleanHead(const OrganisedCloud& cloud, std::uint8_t headIndex, const Plane& floor,
                             const ScanVolume& volume, float focalLengthPx, const CleaningOptions& options,
                             std::vector<Surfel>& out) {
  HeadCleaningReport report;
  const int w = cloud.width, h = cloud.height;
  const float radiusSquared = float(volume.radiusMm * volume.radiusMm);
  auto at = [&](int x, int y) -> const Eigen::Vector3f* {
    if (x < 0 || y < 0 || x >= w || y >= h) return nullptr;
    const std::size_t i = std::size_t(y) * w + x;
    return cloud.isValid(i) ? &cloud.points[i] : nullptr;
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      if (!cloud.isValid(i)) continue;
      ++report.triangulated;
      const Eigen::Vector3f& p = cloud.points[i];
      const float height = floor.height(p);
      if (height < options.floorMarginMm) {
        ++report.floor;
        continue;
      }
      if (p.x() * p.x() + p.z() * p.z() > radiusSquared || p.y() > float(volume.heightMm)) {
        ++report.outsideVolume;
        continue;
      }
      // A pixel covers distance / f millimetres; a neighbour farther than a few of those is
      // across a depth discontinuity, and a point without all its neighbours is an edge or
      // a flying pixel (a mix of foreground and background).
      const Eigen::Vector3f toViewpoint = cloud.viewpoint - p;
      const float distance = toViewpoint.norm();
      const float maxEdge = options.edgeFactor * distance / focalLengthPx;
      const Eigen::Vector3f* neighbours[4] = {at(x - 1, y), at(x + 1, y), at(x, y - 1), at(x, y + 1)};
      int connected = 0;
      for (auto*& q : neighbours) {
        if (q != nullptr && (*q - p).squaredNorm() > maxEdge * maxEdge) q = nullptr;
        connected += q != nullptr;
      }
      if (connected < options.minConnected) {
        ++report.flying;
        continue;
      }
      const Eigen::Vector3f dx = (neighbours[1] ? *neighbours[1] : p) - (neighbours[0] ? *neighbours[0] : p);
      const Eigen::Vector3f dy = (neighbours[3] ? *neighbours[3] : p) - (neighbours[2] ? *neighbours[2] : p);
      Eigen::Vector3f normal = dx.cross(dy);
      const float length = normal.norm();
      if (!(length > 0)) {
        ++report.flying;
        continue;
      }
      normal /= length;
      float cosine = normal.dot(toViewpoint) / distance;
      if (cosine < 0) {  // face the head that saw it: that side is outside the body
        normal = -normal;
        cosine = -cosine;
      }
      // Near the floor, a point that faces up is the platform seen a little high (noise,
      // grazing view); the feet's sides near the floor face sideways and stay.
      if (height < options.platformBandMm && normal.dot(floor.normal) > options.platformNormalCosine) {
        ++report.floor;
        continue;
      }
      if (cosine < options.minViewCosine) {
        ++report.grazing;
        continue;
      }
      out.push_back({p, normal, cloud.confidence[i], cloud.confidence[i] * cosine, headIndex});
      ++report.kept;
    }
  }
  return report;
}

}  // namespace scanstation
