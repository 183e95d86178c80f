#include "scanstation/garment/sketch_garment.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "scanstation/garment/front_profile.hpp"
#include "part_weave.hpp"
#include "strap_sewing.hpp"
#include "scanstation/garment/curve_evolution.hpp"

namespace scanstation::garment {

using body::BodyPart;
using body::Point2;

namespace {

constexpr float levelSpacingMm = 20;  // the grid of levels, from the floor
constexpr float ringEdgeMm = 24;      // along the coarse rings
constexpr float sectionEdgeMm = 8;    // along a body section while it is shaped
constexpr float clearanceMm = 4;      // between the body and a garment that touches it (delta of eq. 6-3)
constexpr float growthStepMm = 4;     // of the wavefront
constexpr float sampleMm = 2;         // along a fitted curve
constexpr float sideReachMm = 60;     // past a side's end, where it still holds
constexpr float reachMm = 800;        // the farthest an outline's control point may be from the body's sides

// A side of a ring in the front view: x is a section point's second coordinate.
float frontX(const Point2& p) { return p.y(); }

std::pair<float, float> frontExtent(const std::vector<Point2>& ring) {
  float lo = 1e30f, hi = -1e30f;
  for (const Point2& p : ring) lo = std::min(lo, frontX(p)), hi = std::max(hi, frontX(p));
  return {lo, hi};
}

struct Outline {  // the front view's sides at one level, where drawn
  std::optional<float> low, high;
};

// Grows `base` out to the outline (6.3.5): by `flare` as a wavefront at one speed all round, by the
// rest in proportion to how sideways each point faces (the garment stays on the body at its front
// and back); then stretches each side about the middle to the outline's extent exactly -- in, too,
// where cloth fallen from above is wider than the outline, but never nearer the body's own extent
// `body` than the clearance: the garment cannot be tighter than the body.
Ring fitToOutline(Ring base, const Outline& outline, float flare, std::pair<float, float> body) {
  const auto [lo, hi] = frontExtent(base);
  const float dLow = outline.low ? std::max(0.0f, lo - *outline.low) : 0.0f;
  const float dHigh = outline.high ? std::max(0.0f, *outline.high - hi) : 0.0f;
  if (dLow > 0 || dHigh > 0) {
    const float width = std::max(hi - lo, 1.0f);
    base = growRing(
        std::move(base),
        [&](const Point2& p, const Point2& n) {
          const float sideways = n.y() < 0 ? -n.y() * dLow : n.y() * dHigh;
          const float round = dLow + (dHigh - dLow) * std::clamp((frontX(p) - lo) / width, 0.0f, 1.0f);
          return (1 - flare) * sideways + flare * round;
        },
        growthStepMm);
  }
  const auto [gLo, gHi] = frontExtent(base);
  const float middle = 0.5f * (lo + hi);
  const float targetLow = outline.low ? std::min(*outline.low, body.first - clearanceMm) : gLo;
  const float targetHigh = outline.high ? std::max(*outline.high, body.second + clearanceMm) : gHi;
  const float sLow = middle - gLo > 1 ? (middle - targetLow) / (middle - gLo) : 1, sHigh = gHi - middle > 1 ? (targetHigh - middle) / (gHi - middle) : 1;
  for (Point2& p : base) {
    const float x = frontX(p);
    p.y() = middle + (x - middle) * (x < middle ? sLow : sHigh);
  }
  return resampleRing(base, ringEdgeMm);
}

// A side's x at height y; a little past its ends (a hem drawn lower than the side reached, a
// cuff square to a slanting arm), the x of the end: the side goes on straight down to the edge.
std::optional<float> sideNear(const std::vector<Point2>& side, CurveRole role, float y) {
  if (auto x = sideAt(side, role, y)) return x;
  const auto [low, high] = std::ranges::minmax_element(side, {}, [](const Point2& p) { return p.y(); });
  if (y < low->y() && y > low->y() - sideReachMm) return low->x();
  if (y > high->y() && y < high->y() + sideReachMm) return high->x();
  return std::nullopt;
}

Ring offsetAlongNormals(Ring ring, float by) {
  const std::vector<Point2> normals = curveNormals(ring);
  for (std::size_t i = 0; i < ring.size(); ++i) ring[i] += by * normals[i];
  return ring;
}

struct Sleeve {
  BodyPart arm;
  float end = 0;  // the height of its cuff
  std::vector<Point2> low, high;  // its sides, sampled
};

class SketchBuilder {
 public:
  SketchBuilder(const DressForm& form, const SketchOutline& outline) : form_(form), outline_(outline), b_(form.levels()) {}

  Result<SketchGarment> run() {
    if (Status s = withinReach(); !s) return fail(s.error());
    const FrontProfile profile = FrontProfile::of(form_);
    for (const SketchCurve& c : outline_.curves) sampled_.push_back(c.spline.sample(sampleMm));
    const std::vector<Point2>* trunkSides[2] = {curve(SketchSegment::Trunk, CurveRole::LowSide), curve(SketchSegment::Trunk, CurveRole::HighSide)};
    if (!trunkSides[0] && !trunkSides[1]) return fail(ErrorCode::InvalidInput, "the outline has no side of the garment's body");
    for (std::size_t i = 0; i < 2; ++i)
      if (trunkSides[i]) trunkSides_[i] = *trunkSides[i];
    takeSleeves(profile);
    if (Status s = takeEdges(profile); !s) return fail(s.error());

    const bool skirtLike = outline_.category == SketchCategory::Skirt || outline_.category == SketchCategory::Dress;
    hangY_ = outline_.category == SketchCategory::Skirt ? b_.waist : b_.chest;
    flareStart_ = skirtLike ? hipLevel(profile) : b_.waist;
    flareFull_ = b_.crotch - 0.05f * b_.stature;

    std::vector<float> keys{bottom_, top_, hangY_, b_.crotch - 3, b_.crotch + 3};
    for (float armpit : b_.armpits) keys.insert(keys.end(), {armpit - 3, armpit + 3});
    for (const Sleeve& s : sleeves_) keys.push_back(s.end);
    const std::vector<float> heights = gridLevels(std::min(bottom_, lowestSleeveEnd()), top_, keys);
    // Edges within a level's merging distance of another key are at that key's level.
    const auto snap = [&](float& y) { y = *std::ranges::min_element(heights, {}, [&](float h) { return std::abs(h - y); }); };
    snap(bottom_), snap(top_), snap(hangY_);
    for (Sleeve& s : sleeves_) snap(s.end);
    // Top down, for the cloth to fall from the level it hangs from.
    const std::map<float, Ring> fallen = fallenHulls(heights.front());
    std::vector<PartLevel> levels(heights.size());
    for (std::size_t i = 0; i < heights.size(); ++i) {
      const float y = heights[i];
      const std::vector<PartContour> section = form_.sectionAt(y);
      Ring base = y >= bottom_ && y <= top_ ? trunkBase(section, y) : Ring{};
      if (const auto above = fallen.lower_bound(y); !base.empty() && above != fallen.end()) {
        base.insert(base.end(), above->second.begin(), above->second.end());
        base = resampleRing(body::convexHull(std::move(base)), sectionEdgeMm);
      }
      levels[i] = {y, ringsAt(y, section, std::move(base))};
    }
    auto woven = weaveParts(levels, name());
    if (!woven) return fail(woven.error());
    auto drawnStraps = strapsDrawn(profile);
    if (!drawnStraps) return fail(drawnStraps.error());
    const std::vector<Strap>& straps = *drawnStraps;
    if (!straps.empty()) {
      std::vector<std::uint32_t> topRing;
      for (std::uint32_t v = 0; v < woven->vertexLevels.size(); ++v)
        if (woven->vertexLevels[v] + 1 == levels.size()) topRing.push_back(v);
      if (Status s = sewStraps(*woven, topRing, top_, straps, form_, clearanceMm); !s) return fail(s.error());
    }
    SketchGarment out;
    Garment& g = out.garment;
    g.name = name();
    g.parameters = {{"tension", outline_.tension}};
    g.colour = colour();
    g.mesh = std::move(woven->mesh);
    g.faceParts = std::move(woven->faceParts);
    g.hanging.assign(g.mesh.vertices.size(), 0);
    g.sketch = outline_;
    out.covered = coveredVertices();
    out.hem = bottom_, out.top = top_;
    for (const Sleeve& s : sleeves_) out.sleeveEnds.push_back(s.end);
    out.straps = straps.size();
    return out;
  }

 private:
  const std::vector<Point2>* curve(SketchSegment segment, CurveRole role) const {
    for (std::size_t i = 0; i < outline_.curves.size(); ++i)
      if (outline_.curves[i].segment == segment && outline_.curves[i].role == role) return &sampled_[i];
    return nullptr;
  }

  static std::pair<float, float> heights(const std::vector<Point2>& line) {
    float lo = 1e30f, hi = -1e30f;
    for (const Point2& p : line) lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
    return {lo, hi};
  }

  // The height of an edge, if drawn across its segment (from one side of the segment's axis to the
  // other): a hem's mean height within the trunk's span, which it may overshoot; a cuff's mean
  // height, all of it, since square to a slanting arm it spans a range of heights.
  std::optional<float> edge(const FrontProfile& profile, SketchSegment segment, CurveRole role) const {
    const std::vector<Point2>* line = curve(segment, role);
    if (!line) return std::nullopt;
    bool before = false, after = false;
    for (const Point2& p : *line) {
      const float offset = p.x() - profile.axisX(segment, p.y());
      before = before || offset < 0, after = after || offset > 0;
    }
    if (!before || !after) return std::nullopt;
    if (segment != SketchSegment::Trunk) return edgeHeight(*line, -maxSketchCoordinateMm, maxSketchCoordinateMm);
    const auto [lo, hi] = heights(*line);
    const Span* span = profile.at(segment, 0.5f * (lo + hi));
    return span ? edgeHeight(*line, span->lo, span->hi) : std::nullopt;
  }

  void takeSleeves(const FrontProfile& profile) {
    if (outline_.category == SketchCategory::Skirt) return;
    for (auto [segment, arm] : {std::pair{SketchSegment::LeftArm, BodyPart::LeftArm}, std::pair{SketchSegment::RightArm, BodyPart::RightArm}}) {
      const std::vector<Point2>* low = curve(segment, CurveRole::LowSide);
      const std::vector<Point2>* high = curve(segment, CurveRole::HighSide);
      if (!low && !high) continue;
      Sleeve s{arm, 1e30f, low ? *low : std::vector<Point2>{}, high ? *high : std::vector<Point2>{}};
      for (const std::vector<Point2>* side : {low, high})
        if (side) s.end = std::min(s.end, heights(*side).first);
      if (auto cuff = edge(profile, segment, CurveRole::BottomEdge)) s.end = *cuff;
      s.end = std::clamp(s.end, b_.wrist + 0.01f * b_.stature, armpitOf(arm) - 0.02f * b_.stature);  // the library's sleeves' range
      sleeves_.push_back(std::move(s));
    }
  }

  // Each shoulder's strap, between its drawn edges, either side of the trunk's axis (one edge
  // drawn, or two closer than 20 mm: a strap 30 mm wide about them); only on a garment without
  // sleeves. Straps that overlap are refused.
  Result<std::vector<Strap>> strapsDrawn(const FrontProfile& profile) const {
    std::vector<Strap> out;
    if (!sleeves_.empty()) return out;
    const float middle = profile.axisX(SketchSegment::Trunk, top_);
    for (bool low : {true, false}) {
      float lo = 1e30f, hi = -1e30f;
      for (std::size_t i = 0; i < outline_.curves.size(); ++i) {
        if (outline_.curves[i].role != CurveRole::Strap) continue;
        const std::vector<Point2>& line = sampled_[i];
        float mean = 0;
        for (const Point2& p : line) mean += p.x() / float(line.size());
        if ((mean < middle) != low) continue;
        for (const Point2& p : line)
          if (p.y() > top_) lo = std::min(lo, p.x()), hi = std::max(hi, p.x());
      }
      if (lo > hi) continue;
      if (hi - lo < 20) lo = 0.5f * (lo + hi) - 15, hi = lo + 30;
      out.push_back({lo, hi});
    }
    if (out.size() == 2 && out[0].xHigh >= out[1].xLow)
      return fail(ErrorCode::InvalidInput, fmt::format("the two straps overlap, at x {:.0f} to {:.0f} mm: draw one over each shoulder", out[1].xLow, out[0].xHigh));
    return out;
  }

  float armpitOf(BodyPart arm) const { return b_.armpits[arm == BodyPart::LeftArm ? body::Left : body::Right]; }

  Status takeEdges(const FrontProfile& profile) {
    float sideLow = 1e30f, sideHigh = -1e30f;
    for (const std::vector<Point2>& side : trunkSides_)
      if (!side.empty()) {
        const auto [lo, hi] = heights(side);
        sideLow = std::min(sideLow, lo), sideHigh = std::max(sideHigh, hi);
      }
    bottom_ = edge(profile, SketchSegment::Trunk, CurveRole::BottomEdge).value_or(sideLow);
    const float neckline = b_.neck - 0.01f * b_.stature;
    top_ = edge(profile, SketchSegment::Trunk, CurveRole::TopEdge).value_or(sleeves_.empty() ? sideHigh : neckline);
    // Without sleeves a garment's body stops under the arms; a skirt stops under the bust.
    const float highest = outline_.category == SketchCategory::Skirt ? b_.chest : sleeves_.empty() ? b_.armpit - 0.01f * b_.stature : neckline;
    top_ = std::min(top_, highest);
    bottom_ = std::max(bottom_, b_.floor + 0.02f * b_.stature);
    if (top_ - bottom_ < 2 * levelSpacingMm)
      return fail(ErrorCode::InvalidInput, fmt::format("the garment's body would be {:.0f} mm long, between {:.0f} and {:.0f} mm: draw its sides longer",
                                                       std::max(0.0f, top_ - bottom_), bottom_, top_));
    return {};
  }

  // Where the trunk is widest between the crotch and the waist: the seat a skirt hangs from.
  float hipLevel(const FrontProfile& profile) const {
    float best = b_.crotch, widest = 0;
    for (float y = b_.crotch; y <= b_.waist; y += 10)
      if (const Span* s = profile.at(SketchSegment::Trunk, y); s && s->hi - s->lo > widest) widest = s->hi - s->lo, best = y;
    return best;
  }

  float lowestSleeveEnd() const {
    float y = 1e30f;
    for (const Sleeve& s : sleeves_) y = std::min(y, s.end);
    return y;
  }

  // The grid's levels in [low, high], and the keys exactly; a grid level within a quarter spacing
  // of a key gives way to it. (Not part_weave's levelsBetween, which spaces levels evenly between
  // the keys: that would move every level when an edit moves an edge.)
  std::vector<float> gridLevels(float low, float high, std::vector<float> keys) const {
    std::erase_if(keys, [&](float y) { return y < low || y > high; });
    std::vector<float> out = keys;
    for (long k = gridIndexAbove(low); gridY(k) <= high; ++k)
      if (std::ranges::none_of(keys, [&](float key) { return std::abs(key - gridY(k)) < 0.25f * levelSpacingMm; })) out.push_back(gridY(k));
    std::ranges::sort(out);
    out.erase(std::unique(out.begin(), out.end(), [](float a, float b) { return b - a < 2; }), out.end());
    return out;
  }

  // The grid's levels, fixed to the body.
  float gridY(long k) const { return b_.floor + levelSpacingMm * float(k); }
  long gridIndexAbove(float y) const { return long(std::ceil((y - b_.floor) / levelSpacingMm)); }

  // At each grid level from the hanging level down to `lowest`, the hull of the trunk's sections
  // there and at every grid level above it: where cloth hanging from that level falls. Of the body
  // alone, on the grid alone, so that no edit of the outline moves it.
  std::map<float, Ring> fallenHulls(float lowest) const {
    std::map<float, Ring> out;
    Ring hull;
    for (long k = gridIndexAbove(hangY_ + 1e-3f) - 1; gridY(k) >= lowest - levelSpacingMm; --k) {
      const float y = gridY(k);
      Ring base = trunkBase(form_.sectionAt(y), y);
      base.insert(base.end(), hull.begin(), hull.end());
      if (base.size() >= 3) hull = resampleRing(body::convexHull(std::move(base)), sectionEdgeMm);
      if (!hull.empty()) out[y] = hull;
    }
    return out;
  }

  // Every control point within reach of the body: a point dragged metres away would make a garment
  // of millions of triangles.
  Status withinReach() const {
    const AxisAlignedBox box = form_.surface().mesh.bounds();
    for (std::size_t i = 0; i < outline_.curves.size(); ++i)
      for (std::size_t k = 0; k < outline_.curves[i].spline.controls.size(); ++k) {
        const Point2& p = outline_.curves[i].spline.controls[k];
        if (p.x() < box.min.x() - reachMm || p.x() > box.max.x() + reachMm || p.y() < box.min.y() - 100 || p.y() > box.max.y() + 100)
          return fail(ErrorCode::InvalidInput,
                      fmt::format("control point {}:{} ({} {}) at ({:.0f}, {:.0f}) is out of the body's reach: an outline stays within {:.0f} mm of "
                                  "the body's sides, and between its feet and its crown",
                                  i, k, segmentName(outline_.curves[i].segment), roleName(outline_.curves[i].role), p.x(), p.y(), reachMm));
      }
    return {};
  }

  // The trunk's section at y, its hollows spanned: one contour, shaped by the tension; the legs
  // below the crotch, or a contour in pieces, by their hull.
  Ring trunkBase(const std::vector<PartContour>& section, float y) const {
    std::vector<const PartContour*> trunk;
    for (const PartContour& c : section)
      if (isTrunk(c.part) || (isLeg(c.part) && y < b_.crotch)) trunk.push_back(&c);
    if (trunk.empty()) return {};
    if (trunk.size() == 1) return fillHollows(resampleRing(trunk[0]->contour.points, sectionEdgeMm), ShapeTension{outline_.tension});
    std::vector<Point2> all;
    for (const PartContour* c : trunk) all.insert(all.end(), c->contour.points.begin(), c->contour.points.end());
    return resampleRing(body::convexHull(std::move(all)), sectionEdgeMm);
  }

  std::vector<Point2> trunkBody(const std::vector<PartContour>& section, float y) const {
    std::vector<Point2> all;
    for (const PartContour& c : section)
      if (isTrunk(c.part) || (isLeg(c.part) && y < b_.crotch)) all.insert(all.end(), c.contour.points.begin(), c.contour.points.end());
    return all;
  }

  Outline trunkOutline(float y) const {
    Outline o;
    if (!trunkSides_[0].empty()) o.low = sideNear(trunkSides_[0], CurveRole::LowSide, y);
    if (!trunkSides_[1].empty()) o.high = sideNear(trunkSides_[1], CurveRole::HighSide, y);
    // Over the shoulders the sleeves' outer sides are the garment's.
    for (const Sleeve& s : sleeves_) {
      if (y < armpitOf(s.arm)) continue;
      if (s.arm == BodyPart::RightArm && !s.low.empty())
        if (auto x = sideNear(s.low, CurveRole::LowSide, y)) o.low = x;
      if (s.arm == BodyPart::LeftArm && !s.high.empty())
        if (auto x = sideNear(s.high, CurveRole::HighSide, y)) o.high = x;
    }
    return o;
  }

  float flareAt(float y) const { return std::clamp((flareStart_ - y) / std::max(flareStart_ - flareFull_, 1.0f), 0.0f, 1.0f); }

  // The level's rings: the trunk's from its base (its section shaped and fallen), the sleeves'.
  std::vector<PartRing> ringsAt(float y, const std::vector<PartContour>& section, Ring base) const {
    std::vector<PartRing> rings;
    if (!base.empty()) {
      std::vector<Point2> body = trunkBody(section, y);
      Ring ring = fitToOutline(offsetAlongNormals(std::move(base), clearanceMm), trunkOutline(y), flareAt(y), frontExtent(body));
      if (!ring.empty()) rings.push_back({BodyPart::Torso, std::move(ring), std::move(body)});
    }
    for (const Sleeve& s : sleeves_) {
      if (y < s.end) continue;
      for (const PartContour& c : section) {
        if (c.part != s.arm) continue;
        Outline o;
        if (!s.low.empty()) o.low = sideNear(s.low, CurveRole::LowSide, y);
        if (!s.high.empty()) o.high = sideNear(s.high, CurveRole::HighSide, y);
        Ring ring = fitToOutline(offsetHull(c.contour.points, clearanceMm, sectionEdgeMm), o, 1, frontExtent(c.contour.points));
        if (!ring.empty()) rings.push_back({s.arm, std::move(ring), c.contour.points});
      }
    }
    for (PartRing& sleeve : rings) {
      if (!isArm(sleeve.part)) continue;
      for (PartRing& trunk : rings)
        if (isTrunk(trunk.part)) separateFrom({sleeve.ring, sleeve.body}, {trunk.ring, trunk.body}, 0, 2, 2, ringEdgeMm);
    }
    return rings;
  }

  std::vector<std::uint8_t> coveredVertices() const {
    const body::BodySurface& surface = form_.surface();
    std::vector<std::uint8_t> covered(surface.mesh.vertices.size(), 0);
    for (std::size_t v = 0; v < covered.size(); ++v) {
      const float y = surface.mesh.vertices[v].y();
      const BodyPart part = surface.vertexParts[v];
      if (!(y > bottom_ + 1 && y < top_ - 1) && !isArm(part)) continue;
      if (isArm(part)) {
        const bool underShoulder = y > armpitOf(part) && y < top_ - 1;
        const bool underSleeve = std::ranges::any_of(sleeves_, [&](const Sleeve& s) { return s.arm == part && y > s.end + 1 && y < top_ - 1; });
        covered[v] = underShoulder || underSleeve;
      } else {
        covered[v] = part != BodyPart::Head;
      }
    }
    return covered;
  }

  std::string name() const { return fmt::format("sketched_{}", categoryName(outline_.category)); }

  std::array<float, 4> colour() const {
    switch (outline_.category) {
      case SketchCategory::Coat: return {0.35f, 0.25f, 0.18f, 1};
      case SketchCategory::Skirt: return {0.55f, 0.1f, 0.2f, 1};
      case SketchCategory::Dress: return {0.15f, 0.3f, 0.6f, 1};
      case SketchCategory::Top: return {0.85f, 0.8f, 0.7f, 1};
    }
    return {0.8f, 0.8f, 0.8f, 1};
  }

  const DressForm& form_;
  const SketchOutline& outline_;
  const BodyLevels& b_;
  std::vector<std::vector<Point2>> sampled_;  // per curve
  std::array<std::vector<Point2>, 2> trunkSides_;  // the trunk's low and high sides, sampled (empty where not drawn)
  std::vector<Sleeve> sleeves_;
  float bottom_ = 0, top_ = 0, hangY_ = 0, flareStart_ = 0, flareFull_ = 0;
};

}  // namespace

Result<SketchGarment> makeSketchGarment(const DressForm& form, const SketchOutline& outline) { return SketchBuilder(form, outline).run(); }

}  // namespace scanstation::garment
