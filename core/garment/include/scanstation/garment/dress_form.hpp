#pragma once
// A semantic body made ready for fitting garments, once, so that every garment made or changed on
// it (a drag on the touch screen) costs only the garment: the body's surface can be cut at any
// height, each contour named by its part, and its distance field answers the penetration tests.

#include <memory>
#include <vector>

#include "scanstation/body/body_files.hpp"
#include "scanstation/body/body_surface.hpp"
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
  std::array<float, 2> armpits{};  // left, right: where each arm joins the shoulders
};
// From the body's key levels and its measurements' waist, chest, wrists and ankles.
Result<BodyLevels> bodyLevels(const body::KeyLevels& levels, const body::Measurements& measurements);

class DressForm {
 public:
  // `surface` (with its face and vertex parts) must outlive the form.
  static Result<DressForm> create(const body::BodySurface& surface, const BodyLevels& levels);
  DressForm(DressForm&&) noexcept;
  DressForm& operator=(DressForm&&) noexcept;
  ~DressForm();

  const body::BodySurface& surface() const { return *surface_; }
  const BodyLevels& levels() const { return levels_; }
  const MeshDistanceQuery& distance() const { return distance_; }
  // The surface's exact contours at height y, each with the part most of its faces there have.
  // Kept for the next call at the same y (thread-safe): a sketch's body-fixed grid asks for the
  // same heights on every rebuild, every frame of a drag.
  std::vector<PartContour> sectionAt(float y) const;
  // The surface's contours in any plane (a strap's, front to back over a shoulder).
  std::vector<body::Contour> sectionThrough(const body::SectionPlane& plane) const { return sections_->section(plane); }

 private:
  DressForm(const body::BodySurface& surface, std::unique_ptr<body::SurfaceSections> sections, MeshDistanceQuery distance,
            BodyLevels levels);
  struct SectionCache;
  std::vector<PartContour> cutAt(float y) const;  // sectionAt, uncached

  const body::BodySurface* surface_;
  std::unique_ptr<body::SurfaceSections> sections_;
  std::unique_ptr<SectionCache> kept_;  // behind a pointer: the form stays movable
  MeshDistanceQuery distance_;
  BodyLevels levels_;
};

}  // namespace scanstation::garment
