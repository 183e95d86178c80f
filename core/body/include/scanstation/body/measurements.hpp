#pragma once
// Key features, the reference skeleton and a tailor's measurements (thesis 5.4), taken on the
// dense sections of the input -- not on the simplified mesh -- so their accuracy does not depend
// on the level of detail. Girths are tape-measure girths: the perimeter of the section's convex
// hull, with the raw contour length beside it. Torso girths lie on horizontal planes, limb girths
// on planes perpendicular to the limb's skeleton.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "scanstation/body/segmentation.hpp"

namespace scanstation::body {

struct Girth {
  std::string name;
  float value = 0;          // tape length, mm
  float contourLength = 0;  // the section's own perimeter, mm
  BodyPart part = BodyPart::Torso;
  Eigen::Vector3f point{0, 0, 0};   // on the plane, inside the measured section
  Eigen::Vector3f normal{0, 1, 0};  // the plane's unit normal
  float bridged = 0;                // fraction of the contour that bridges missing data
};

struct Length {
  std::string name;
  float value = 0;
  std::vector<Eigen::Vector3f> path;  // where it was taken: its end points, or the path along
};

struct Landmark {
  std::string name;
  Eigen::Vector3f position{0, 0, 0};
};

struct SkeletonChain {
  BodyPart part = BodyPart::Torso;
  std::vector<Eigen::Vector3f> joints;  // section centroids, bottom to top
};

struct Measurements {
  float stature = 0;
  std::vector<Girth> girths;
  std::vector<Length> lengths;
  std::vector<Landmark> landmarks;
  std::vector<SkeletonChain> skeleton;

  const Girth* girth(std::string_view name) const;
  const Length* length(std::string_view name) const;
  const Landmark* landmark(std::string_view name) const;
};

// The tape girth of `surface` in `plane`: the contour containing the plane's origin, searched
// within `reach` of it; not found when no contour contains the origin.
struct PlaneGirth {
  float tape = 0;
  float contour = 0;
  float bridged = 0;
  bool found = false;
};
PlaneGirth girthInPlane(const SurfaceSections& surface, const SectionPlane& plane, float reach);

Result<Measurements> measureBody(const SliceStack& stack, const Segmentation& segmentation, const SurfaceSections& surface);

}  // namespace scanstation::body
