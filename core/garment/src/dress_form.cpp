#include "scanstation/garment/dress_form.hpp"

#include <algorithm>
#include <cmath>

#include "scanstation/body/slice_stack.hpp"

namespace scanstation::garment {

namespace {

Result<BodyLevels> levelsOf(const body::SemanticBody& body) {
  const body::Segmentation& seg = body.segmentation;
  const body::Measurements& m = body.measurements;
  const body::Girth* waist = m.girth("waist");
  const body::Girth* chest = m.girth("chest");
  const body::Landmark* leftWrist = m.landmark("left_wrist");
  const body::Landmark* rightWrist = m.landmark("right_wrist");
  const body::Landmark* leftAnkle = m.landmark("left_ankle");
  const body::Landmark* rightAnkle = m.landmark("right_ankle");
  if (!waist || !chest || !leftWrist || !rightWrist || !leftAnkle || !rightAnkle)
    return fail(ErrorCode::InvalidInput, "the body lacks the waist, chest, wrists or ankles that garments are placed by");
  BodyLevels l;
  l.floor = seg.floorY;
  l.stature = seg.stature();
  l.crotch = seg.crotchY;
  l.waist = waist->point.y();
  l.chest = chest->point.y();
  l.armpit = std::min(seg.armpitY[body::Left], seg.armpitY[body::Right]);
  l.neck = seg.neckY;
  l.wrist = std::max(leftWrist->position.y(), rightWrist->position.y());
  l.ankle = std::max(leftAnkle->position.y(), rightAnkle->position.y());
  return l;
}

}  // namespace

DressForm::DressForm(const body::SemanticBody& body, std::unique_ptr<body::SurfaceSections> sections, MeshDistanceQuery distance,
                     BodyLevels levels)
    : body_(&body), sections_(std::move(sections)), distance_(std::move(distance)), levels_(levels) {}

Result<DressForm> DressForm::create(const body::SemanticBody& body) {
  auto levels = levelsOf(body);
  if (!levels) return fail(levels.error());
  if (body.stack.slices.empty() || body.stack.spacing <= 0) return fail(ErrorCode::InvalidInput, "the body has no sections");
  auto sections = body::meshSections(body.surface.mesh);
  if (!sections) return fail(sections.error());
  auto distance = MeshDistanceQuery::create(body.surface.mesh);
  if (!distance) return fail(distance.error());
  return DressForm(body, std::move(*sections), std::move(*distance), *levels);
}

std::vector<PartContour> DressForm::sectionAt(float y) const {
  const body::SliceStack& stack = body_->stack;
  const float first = stack.slices.front().y;
  const auto nearest = std::size_t(std::clamp(std::lround((y - first) / stack.spacing), 0L, long(stack.slices.size()) - 1));
  std::vector<PartContour> out;
  for (body::Contour& contour : sections_->section(body::SectionPlane::horizontal(y))) {
    // The part of the body's own section it overlaps, at the nearest slice or the ones beside it.
    for (std::size_t k : {nearest, nearest > 0 ? nearest - 1 : nearest, std::min(nearest + 1, stack.slices.size() - 1)}) {
      const auto& slice = stack.slices[k].contours;
      const auto hit = std::ranges::find_if(slice, [&](const body::Contour& c) { return body::contoursOverlap(c, contour); });
      if (hit == slice.end()) continue;
      out.push_back({body_->segmentation.parts[k][std::size_t(hit - slice.begin())], std::move(contour)});
      break;
    }
  }
  return out;
}

}  // namespace scanstation::garment
