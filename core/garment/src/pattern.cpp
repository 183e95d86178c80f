#include "scanstation/garment/pattern.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <optional>
#include <ranges>

#include "garment_rings.hpp"
#include "scanstation/body/ring_weave.hpp"

namespace scanstation::garment {

using body::BodyPart;

namespace {

constexpr float levelSpacingMm = 20;  // between a coarse pattern's rings
constexpr float ringEdgeMm = 24;      // along them
constexpr float clearanceMm = 2;      // kept between a garment's rings, and from the body when rings are moved
constexpr float minLevelGapMm = 2;

bool isArm(BodyPart p) { return p == BodyPart::LeftArm || p == BodyPart::RightArm; }
bool isLeg(BodyPart p) { return p == BodyPart::LeftLeg || p == BodyPart::RightLeg; }
bool isTrunk(BodyPart p) { return p == BodyPart::Torso || p == BodyPart::Chest; }

// Whether a ring of `lower`'s part may merge into one of `upper`'s at the next level, when no ring
// of its own part goes on there: arms and torso into the shoulders (or, between the two armpits'
// heights, an arm into the torso), legs into the pelvis.
bool mergesInto(BodyPart lower, BodyPart upper) {
  if (upper == BodyPart::Chest) return lower == BodyPart::Torso || isArm(lower);
  return upper == BodyPart::Torso && (isLeg(lower) || isArm(lower));
}

struct PartRing {
  BodyPart part;
  Ring ring;
  std::vector<body::Point2> body;  // the section it was grown from
};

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
    body::RingStack stack;
    std::vector<std::vector<BodyPart>> parts;
    for (float y : levels(low, high, keys)) {
      std::vector<PartRing> rings = ringsAt(y);
      if (rings.empty()) continue;
      stack.levels.push_back({y, {}});
      parts.emplace_back();
      for (PartRing& r : rings) {
        stack.levels.back().rings.push_back(std::move(r.ring));
        parts.back().push_back(r.part);
      }
    }
    if (stack.levels.size() < 2) return fail(ErrorCode::InvalidInput, fmt::format("{}: the body has no sections between its edges", spec_.name));
    stack.links.resize(stack.levels.size() - 1);
    for (std::size_t k = 0; k + 1 < stack.levels.size(); ++k)
      for (std::uint32_t a = 0; a < parts[k].size(); ++a) {
        const bool goesOn = std::ranges::find(parts[k + 1], parts[k][a]) != parts[k + 1].end();
        for (std::uint32_t c = 0; c < parts[k + 1].size(); ++c)
          if (goesOn ? parts[k + 1][c] == parts[k][a] : mergesInto(parts[k][a], parts[k + 1][c])) stack.links[k].push_back({a, c});
      }
    body::WovenRings woven = body::weaveRings(stack, body::RingEnds::Open);
    if (woven.mesh.triangles.empty()) return fail(ErrorCode::InvalidInput, fmt::format("{}: no surface could be woven", spec_.name));
    Garment garment{spec_.name, p_, spec_.colour, std::move(woven.mesh), {}, {}};
    for (const body::RingPoint& o : woven.origins) garment.hanging.push_back(top_ && stack.levels[o.level].y == b.chest);
    // A triangle covers the part of its lower ring: where a sleeve joins the shoulders, the
    // triangles rising from the sleeve are the sleeve's.
    for (const auto& t : garment.mesh.triangles) {
      const body::RingPoint lowest = std::ranges::min(t | std::views::transform([&](std::uint32_t v) { return woven.origins[v]; }), {},
                                                      &body::RingPoint::level);
      garment.faceParts.push_back(parts[lowest.level][lowest.ring]);
    }
    return garment;
  }

 private:
  // The keys (edges exactly, and where the body's topology changes), and between them levels at
  // most levelSpacingMm apart.
  static std::vector<float> levels(float low, float high, std::vector<float> keys) {
    std::erase_if(keys, [&](float y) { return y < low || y > high; });
    std::ranges::sort(keys);
    std::vector<float> out;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (!out.empty() && keys[i] - out.back() < minLevelGapMm) continue;
      if (!out.empty()) {
        const float from = out.back(), gap = keys[i] - from;
        const int steps = int(std::ceil(gap / levelSpacingMm));
        for (int s = 1; s < steps; ++s) out.push_back(from + gap * float(s) / float(steps));
      }
      out.push_back(keys[i]);
    }
    return out;
  }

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
