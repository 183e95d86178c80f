#pragma once
// A sketched garment's outline (thesis 6.3.1 to 6.3.3): the front-view strokes drawn around a body,
// cut at their corners into pieces, each piece recognised as belonging to the body segment nearest
// to it (the trunk -- with the legs below the crotch, which a skirt goes round -- or an arm), as a
// side of it (running up and down) or an edge across it (a hem, a neckline, a cuff). The pieces of
// one side, or one edge, are grouped and fitted together by one Cardinal spline, whatever order
// they were drawn in and with gaps between them. A curve is inner when it lies on the body in the
// front view (a neckline, a tight side, a strap), outer when it stands away from it (a flare).
// Lines drawn on the body up from a sleeveless garment's top edge are its straps' edges, each its
// own curve.
//
// Editing a control point (6.7) changes the outline; the garment is built again from it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scanstation/garment/cardinal_spline.hpp"
#include "scanstation/garment/dress_form.hpp"
#include "scanstation/garment/sketch_strokes.hpp"

namespace scanstation::garment {

enum class SketchSegment : std::uint8_t { Trunk, LeftArm, RightArm };
std::string_view segmentName(SketchSegment segment);

enum class CurveRole : std::uint8_t {
  LowSide,     // the side toward -x (the viewer's left, the subject's right); x as a function of y
  HighSide,    // toward +x
  BottomEdge,  // a hem or a cuff; y as a function of x
  TopEdge,     // a neckline or a waistband
  Strap,       // one edge of a shoulder strap, drawn up over the shoulder from a sleeveless top edge
};
std::string_view roleName(CurveRole role);

struct SketchCurve {
  SketchSegment segment = SketchSegment::Trunk;
  CurveRole role = CurveRole::LowSide;
  bool inner = false;  // lies over the body in the front view
  CardinalSpline spline;
};

struct SketchOutline {
  SketchCategory category = SketchCategory::Top;
  float tension = 0.8f;  // how taut the garment spans the body's hollows (ShapeTension)
  std::vector<SketchCurve> curves;
  std::vector<std::string> notes;  // strokes, or pieces of them, left out, and why
};

inline constexpr float controlSpacingMm = 40;  // between a fitted curve's control points

// Fails when no stroke makes a side of the trunk (a single dot, a scribble, strokes far from the
// body), saying what was found in each stroke.
Result<SketchOutline> recogniseSketch(const Sketch& sketch, const DressForm& form);

// One control point of an outline moved (6.7): which curve, which of its points, and where to
// (front view, mm).
struct ControlPointMove {
  std::size_t curve = 0, point = 0;
  body::Point2 to{0, 0};
};

// Fails on a curve or point that does not exist or a position that is not finite or outside the
// sketch's frame. (How far from the body an outline may reach is the garment builder's to say.)
Status moveControlPoint(SketchOutline& outline, const ControlPointMove& move);

// Where a curve, sampled as a polyline, is at height y: a side's outermost crossing of that level;
// and an edge's mean height between two x.
std::optional<float> sideAt(const std::vector<body::Point2>& polyline, CurveRole role, float y);
std::optional<float> edgeHeight(const std::vector<body::Point2>& polyline, float xLow, float xHigh);

}  // namespace scanstation::garment
