#include "scanstation/garment/front_profile.hpp"

#include <cmath>

namespace scanstation::garment {

using body::BodyPart;

namespace {

std::optional<SketchSegment> segmentOf(BodyPart part, float y, const BodyLevels& b) {
  switch (part) {
    case BodyPart::Torso:
    case BodyPart::Chest: return SketchSegment::Trunk;
    case BodyPart::LeftLeg:
    case BodyPart::RightLeg: return y <= b.crotch ? std::optional(SketchSegment::Trunk) : std::nullopt;
    case BodyPart::LeftArm: return y < b.armpits[body::Left] ? std::optional(SketchSegment::LeftArm) : std::nullopt;
    case BodyPart::RightArm: return y < b.armpits[body::Right] ? std::optional(SketchSegment::RightArm) : std::nullopt;
    case BodyPart::Head: return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

FrontProfile FrontProfile::of(const DressForm& form) {
  FrontProfile p;
  const BodyLevels& b = form.levels();
  p.floor_ = b.floor;
  p.bins_.resize(std::size_t(std::ceil((b.stature + binMm) / binMm)) + 1);
  const body::BodySurface& s = form.surface();
  for (std::size_t v = 0; v < s.mesh.vertices.size(); ++v) {
    const Eigen::Vector3f& q = s.mesh.vertices[v];
    const auto segment = segmentOf(s.vertexParts[v], q.y(), b);
    const float bin = std::floor((q.y() - p.floor_) / binMm);
    if (!segment || bin < 0 || bin >= float(p.bins_.size())) continue;
    Span& span = p.bins_[std::size_t(bin)][std::size_t(*segment)];
    span.lo = std::min(span.lo, q.x());
    span.hi = std::max(span.hi, q.x());
  }
  // The trunk stands upright about its middle; an arm's axis joins its centres under the armpit
  // and above the wrist.
  p.axes_[0] = {0, b.stature, 0};
  for (SketchSegment arm : {SketchSegment::LeftArm, SketchSegment::RightArm}) {
    const float armpit = b.armpits[arm == SketchSegment::LeftArm ? body::Left : body::Right];
    const float high = armpit - 40, low = std::min(b.wrist + 40, high - 100);
    const Span *a = p.at(arm, high), *c = p.at(arm, low);
    if (a && c) p.axes_[std::size_t(arm)] = {a->centre(), high, (a->centre() - c->centre()) / (high - low)};
  }
  if (const Span* waist = p.at(SketchSegment::Trunk, b.waist)) p.axes_[0].x = waist->centre();
  return p;
}

float FrontProfile::axisX(SketchSegment segment, float y) const {
  const Axis& a = axes_[std::size_t(segment)];
  return a.x + (y - a.y) * a.dxPerDy;
}

body::Point2 FrontProfile::axisDirection(SketchSegment segment) const {
  const Axis& a = axes_[std::size_t(segment)];
  return body::Point2(-a.dxPerDy, -1).normalized();
}

const Span* FrontProfile::at(SketchSegment segment, float y) const {
  const float bin = std::floor((y - floor_) / binMm);
  if (!(bin >= 0 && bin < float(bins_.size()))) return nullptr;
  const Span& span = bins_[std::size_t(bin)][std::size_t(segment)];
  return span.present() ? &span : nullptr;
}

}  // namespace scanstation::garment
