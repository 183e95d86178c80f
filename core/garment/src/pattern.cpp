#include "scanstation/garment/pattern.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <optional>
#include <ranges>

#include "part_weave.hpp"

namespace scanstation::garment {

using body::BodyPart;

namespace {

constexpr float levelSpacingMm = 20;  // between a coarse pattern's rings
constexpr float ringEdgeMm = 24;      // along them
constexpr float clearanceMm = 2;      // kept between a garment's rings, and from the body when rings are moved

class PatternMaker {
 public:
  PatternMaker(const DressForm& form, const GarmentSpec& spec, const Parameters& p) : form_(form), spec_(spec), p_(p) {}

  Result<Garment> run() {
    const BodyLevels& b = form_.levels();
    top_ = spec_.kind == GarmentKind::TShirt || spec_.kind == GarmentKind::LongSleevedTop;
    const float low = top_ ? std::min(p_.at("hem"), p_.at("sleeve")) : p_.at("leg_hem");
    const float high = top_ ? p_.at("neckline") : p_.at("waist");
    std::vector<float> keys{low, high, b.chest, b.crotch - 3, b.crotch + 3};
    for (float armpit : b.armpits) keys.insert(keys.end(), {armpit - 3, armpit + 3});
    if (top_) keys.insert(keys.end(), {p_.at("hem"), p_.at("sleeve")});
    if (spec_.kind == GarmentKind::LooseTrousers || spec_.kind == GarmentKind::Shorts) {
      templateY_ = b.crotch - 0.02f * b.stature;
      keys.push_back(templateY_);
      if (Status s = takeLegTemplates(); !s) return fail(s.error());
    }
    std::vector<PartLevel> parts;
    for (float y : levelsBetween(low, high, keys, levelSpacingMm)) parts.push_back({y, ringsAt(y)});
    auto woven = weaveParts(parts, spec_.name);
    if (!woven) return fail(woven.error());
    Garment garment{spec_.name, p_, spec_.colour, std::move(woven->mesh), std::move(woven->faceParts), {}, {}};
    for (std::uint32_t level : woven->vertexLevels) garment.hanging.push_back(top_ && parts[level].y == b.chest);
    return garment;
  }

 private:
  bool covers(BodyPart part, float y) const { return coversPart(spec_, p_, part, y); }

  float easeOf(BodyPart part) const { return top_ && isArm(part) ? p_.at("sleeve_ease") : p_.at("ease"); }

  bool swept() const { return !templates_[0].empty(); }

  Status takeLegTemplates() {
    for (const PartContour& c : form_.sectionAt(templateY_)) {
      if (!isLeg(c.part)) continue;
      Ring& t = templates_[c.part == BodyPart::LeftLeg ? 0 : 1];
      t = offsetHull(c.contour.points, p_.at("leg_ease"), ringEdgeMm);
      const body::Point2 centre = body::areaCentroid(c.contour.points);
      for (body::Point2& q : t) q -= centre;
    }
    if (templates_[0].empty() || templates_[1].empty())
      return fail(ErrorCode::InvalidInput, fmt::format("{}: no section of both thighs below the crotch to sweep the legs from", spec_.name));
    return {};
  }

  std::vector<PartRing> ringsAt(float y) const {
    std::vector<PartRing> rings;
    for (const PartContour& c : form_.sectionAt(y)) {
      if (!covers(c.part, y)) continue;
      Ring ring;
      if (isLeg(c.part) && swept() && y < templateY_) {
        ring = templates_[c.part == BodyPart::LeftLeg ? 0 : 1];
        const body::Point2 centre = body::areaCentroid(c.contour.points);
        for (body::Point2& q : ring) q += centre;
      } else {
        ring = offsetHull(c.contour.points, isLeg(c.part) && swept() ? p_.at("leg_ease") : easeOf(c.part), ringEdgeMm);
      }
      if (!ring.empty()) rings.push_back({c.part, std::move(ring), c.contour.points});
    }
    separate(rings);
    return rings;
  }

  // Sleeves give way to the shirt's body; trouser legs to each other.
  void separate(std::vector<PartRing>& rings) const {
    for (PartRing& arm : rings) {
      if (!isArm(arm.part)) continue;
      for (PartRing& trunk : rings)
        if (isTrunk(trunk.part))
          separateFrom({arm.ring, arm.body}, {trunk.ring, trunk.body}, easeOf(arm.part) - clearanceMm, clearanceMm, clearanceMm, ringEdgeMm);
    }
    PartRing* legs[2] = {nullptr, nullptr};
    for (PartRing& r : rings)
      if (isLeg(r.part)) legs[r.part == BodyPart::LeftLeg ? 0 : 1] = &r;
    if (legs[0] && legs[1]) {
      const float ease = swept() ? p_.at("leg_ease") : p_.at("ease");
      separateMutually({legs[0]->ring, legs[0]->body}, {legs[1]->ring, legs[1]->body}, std::max(0.0f, ease - clearanceMm), clearanceMm,
                       ringEdgeMm);
    }
  }

  const DressForm& form_;
  const GarmentSpec& spec_;
  const Parameters& p_;
  bool top_ = true;
  float templateY_ = 0;
  std::array<Ring, 2> templates_;  // loose legs: left, right, about their centroid
};

}  // namespace

bool coversPart(const GarmentSpec& spec, const Parameters& p, BodyPart part, float y) {
  if (spec.kind == GarmentKind::TShirt || spec.kind == GarmentKind::LongSleevedTop)
    return y <= p.at("neckline") && ((isTrunk(part) && y >= p.at("hem")) || (isArm(part) && y >= p.at("sleeve")));
  return y <= p.at("waist") && (part == BodyPart::Torso || (isLeg(part) && y >= p.at("leg_hem")));
}

std::vector<std::uint8_t> coveredVertices(const DressForm& form, const GarmentSpec& spec, const Parameters& parameters) {
  const body::BodySurface& surface = form.surface();
  std::vector<std::uint8_t> covered(surface.mesh.vertices.size(), 0);
  for (std::size_t v = 0; v < covered.size(); ++v) {
    // Within a millimetre of an edge, the edge is where the garment stops: not covered.
    const float y = surface.mesh.vertices[v].y();
    const BodyPart part = surface.vertexParts[v];
    covered[v] = coversPart(spec, parameters, part, y - 1) && coversPart(spec, parameters, part, y) && coversPart(spec, parameters, part, y + 1);
  }
  return covered;
}

Result<Garment> makePattern(const DressForm& form, const GarmentSpec& spec, const Parameters& parameters) {
  return PatternMaker(form, spec, parameters).run();
}

}  // namespace scanstation::garment
