#pragma once
// A semantic body made ready for fitting garments, once, so that every garment made or changed on
// it (a drag on the touch screen) costs only the garment: the body's surface can be cut at any
// height, each contour named by its part, and its distance field answers the penetration tests.

#include <memory>
#include <vector>

#include "scanstation/body/semantic_body.hpp"
#include "scanstation/body/surface_sections.hpp"
#include "scanstation/mesh/mesh_distance.hpp"

namespace scanstation::garment {

struct PartContour {
  body::BodyPart part = body::BodyPart::Torso;
  body::Contour contour;
};

// Heights (mm, world Y) of the features garments are placed by.
struct BodyLevels {
  float floor = 0, stature = 0, crotch = 0, waist = 0, chest = 0, armpit = 0, neck = 0, wrist = 0, ankle = 0;
};

class DressForm {
 public:
  static Result<DressForm> create(const body::SemanticBody& body);

  const body::SemanticBody& body() const { return *body_; }
  const BodyLevels& levels() const { return levels_; }
  const MeshDistanceQuery& distance() const { return distance_; }
  // The surface's exact contours at height y, each with the part the body's own section there
  // has; contours of no part (none in a woven body) are left out.
  std::vector<PartContour> sectionAt(float y) const;

 private:
  DressForm(const body::SemanticBody& body, std::unique_ptr<body::SurfaceSections> sections, MeshDistanceQuery distance,
            BodyLevels levels);
  const body::SemanticBody* body_;
  std::unique_ptr<body::SurfaceSections> sections_;
  MeshDistanceQuery distance_;
  BodyLevels levels_;
};

}  // namespace scanstation::garment
