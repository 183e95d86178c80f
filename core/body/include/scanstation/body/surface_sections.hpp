#pragma once
// What the semantic body is cut from: a fused cloud or a closed mesh. Both answer the same
// question -- where does the surface meet this plane? -- as closed contours, so segmentation,
// measurement and meshing do not care which they have.

#include <limits>
#include <memory>
#include <vector>

#include "scanstation/body/section.hpp"
#include "scanstation/common/error.hpp"
#include "scanstation/mesh/point_cloud.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::body {

class SurfaceSections {
 public:
  virtual ~SurfaceSections() = default;

  // The closed contours of the surface in `plane` that come within `reach` of its origin. Only the
  // surface within `reach` is used, so a plane across one limb is not confused by the others.
  virtual std::vector<Contour> section(const SectionPlane& plane,
                                       float reach = std::numeric_limits<float>::infinity()) const = 0;
  // Horizontal sections at each height, on all cores (threads 0: one per core).
  std::vector<std::vector<Contour>> horizontalSections(const std::vector<float>& heights, unsigned threads = 0) const;

  virtual AxisAlignedBox bounds() const = 0;
  // The height the subject stands on: the world floor (y = 0) for a scan, whose lowest millimetres
  // were removed with the floor; the lowest vertex for a mesh.
  virtual float floorHeight() const = 0;
  // The highest surface point above `box` (in x, z), e.g. the crown above the head's sections.
  virtual float topAbove(const Box2& xz) const = 0;
  // True when contours may hold bridged gaps (a scan); a mesh's sections are exact.
  virtual bool measured() const = 0;
};

// Contouring of a cloud (Hoppe-style signed distance to the oriented points, per plane, on a grid
// of `cellMm`): points within `slabMm` of the plane contribute, with Gaussian weights reaching
// `kernelMm`; where the data stops, the contour is bridged to where it resumes and flagged.
struct CloudSectionOptions {
  float cellMm = 2.0f;
  float slabMm = 4.0f;
  float kernelMm = 7.0f;
  float minContourAreaMm2 = 40.0f;  // smaller loops are noise
  float maxBridgeMm = 250.0f;       // longest gap in one section that is bridged
};

Result<std::unique_ptr<SurfaceSections>> cloudSections(const PointCloud& cloud, const CloudSectionOptions& options = {});
Result<std::unique_ptr<SurfaceSections>> meshSections(const TriangleMesh& mesh);

}  // namespace scanstation::body
