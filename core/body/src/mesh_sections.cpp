// Exact sections of a closed mesh: each triangle the plane crosses gives one segment, oriented so
// the inside is on its left; segments meet at the crossed edges and chain into loops.

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "scanstation/body/surface_sections.hpp"

namespace scanstation::body {
namespace {

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
  return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
}

class MeshSections final : public SurfaceSections {
 public:
  explicit MeshSections(const TriangleMesh& mesh) : mesh_(mesh), box_(mesh.bounds()) {}

  std::vector<Contour> section(const SectionPlane& plane, float reach) const override {
    std::vector<float> height(mesh_.vertices.size());
    for (std::size_t i = 0; i < height.size(); ++i) {
      const float h = plane.height(mesh_.vertices[i]);
      height[i] = h == 0.0f ? 1e-6f : h;  // a vertex on the plane counts as above it
    }
    struct Crossing {
      Point2 point;
      std::uint64_t next = 0;
      bool hasNext = false;
    };
    std::unordered_map<std::uint64_t, Crossing> crossings;
    auto crossingOf = [&](std::uint32_t a, std::uint32_t b) -> Crossing& {
      Crossing& c = crossings[edgeKey(a, b)];
      const float t = height[a] / (height[a] - height[b]);
      c.point = plane.project(mesh_.vertices[a] + t * (mesh_.vertices[b] - mesh_.vertices[a]));
      return c;
    };
    for (const auto& tri : mesh_.triangles) {
      const bool above[3] = {height[tri[0]] > 0, height[tri[1]] > 0, height[tri[2]] > 0};
      if (above[0] == above[1] && above[1] == above[2]) continue;
      // Walking the triangle's (outward) edges, the segment runs from the edge that comes down
      // through the plane to the one that goes up: that leaves the inside on its left.
      std::uint64_t from = 0, to = 0;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = tri[std::size_t(k)], b = tri[std::size_t((k + 1) % 3)];
        if (!above[k] && above[(k + 1) % 3]) {
          crossingOf(a, b);
          to = edgeKey(a, b);
        }
        if (above[k] && !above[(k + 1) % 3]) {
          crossingOf(a, b);
          from = edgeKey(a, b);
        }
      }
      Crossing& start = crossings[from];
      start.next = to;
      start.hasNext = true;
    }
    std::vector<Contour> contours;
    for (auto& [key, crossing] : crossings) {
      if (!crossing.hasNext) continue;
      Contour contour;
      std::uint64_t at = key;
      while (true) {
        auto found = crossings.find(at);
        if (found == crossings.end() || !found->second.hasNext) break;
        contour.points.push_back(found->second.point);
        found->second.hasNext = false;
        at = found->second.next;
      }
      contour.bridged.assign(contour.size(), 0);
      removeRepeatedPoints(contour);
      // Clockwise loops are pockets (the mouth, the ear canals): the body's outer surface is what
      // is measured and meshed, as a scan would see it.
      if (contour.size() < 3 || signedArea(contour.points) <= 0) continue;
      if (std::isfinite(reach) && distanceToPolygon(contour.points, Point2(0, 0)) > reach &&
          !contains(contour.points, Point2(0, 0)))
        continue;
      contours.push_back(std::move(contour));
    }
    return contours;
  }

  AxisAlignedBox bounds() const override { return box_; }
  float floorHeight() const override { return box_.min.y(); }
  float topAbove(const Box2& xz) const override {
    float top = box_.min.y();
    for (const Eigen::Vector3f& p : mesh_.vertices)
      if (p.x() >= xz.min.x() && p.x() <= xz.max.x() && p.z() >= xz.min.y() && p.z() <= xz.max.y()) top = std::max(top, p.y());
    return top;
  }
  bool measured() const override { return false; }

 private:
  TriangleMesh mesh_;
  AxisAlignedBox box_;
};

}  // namespace

Result<std::unique_ptr<SurfaceSections>> meshSections(const TriangleMesh& mesh) {
  if (mesh.empty()) return fail(ErrorCode::InvalidInput, "the mesh has no triangles: no body to measure");
  if (Status valid = mesh.validate(); !valid) return fail(valid.error());
  return std::make_unique<MeshSections>(mesh);
}

}  // namespace scanstation::body
