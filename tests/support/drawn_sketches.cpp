#include "drawn_sketches.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>

#include "scanstation/garment/front_profile.hpp"

namespace scanstation::test {

using body::Point2;
using garment::SketchCategory;
using garment::SketchSegment;
using garment::Span;

namespace {

constexpr float stepMm = 10;

// The segment's edge on one side (-1 low x, +1 high x), as far out as it reaches within 30 mm up or
// down (a hand follows the body's outline, not every bump of it); none where the segment is not.
std::optional<float> outerEdge(const garment::FrontProfile& p, SketchSegment segment, float y, int side) {
  std::optional<float> out;
  for (float dy = -30; dy <= 30; dy += 10)
    if (const Span* s = p.at(segment, y + dy)) {
      const float x = side < 0 ? s->lo : s->hi;
      out = !out ? x : side < 0 ? std::min(*out, x) : std::max(*out, x);
    }
  return out;
}

// A side from `top` down to `bottom`, `clearance` out from the segment, flaring out by up to
// `flare` below `flareFrom` (as the square of the distance down, so it leaves the body smoothly).
Polyline side(const garment::FrontProfile& p, SketchSegment segment, int side, float top, float bottom, float clearance, float flare = 0,
              float flareFrom = 0) {
  Polyline out;
  for (float y = top; y >= bottom; y -= stepMm) {
    const auto edge = outerEdge(p, segment, y, side);
    if (!edge) continue;
    const float t = flare > 0 && y < flareFrom ? (flareFrom - y) / (flareFrom - bottom) : 0.0f;
    out.emplace_back(*edge + float(side) * (clearance + flare * t * t), y);
  }
  return out;
}

// An edge across from one side's end to the other's, sagging a little in the middle.
Polyline across(const Point2& from, const Point2& to, float sag) {
  Polyline out;
  for (int i = 0; i <= 20; ++i) {
    const float t = float(i) / 20;
    const Point2 p = from + t * (to - from);
    out.emplace_back(p.x(), p.y() - sag * (1 - (2 * t - 1) * (2 * t - 1)));
  }
  return out;
}

// How far out the body (but its head) reaches on one side at height y: over the shoulders.
float shoulderEdge(const garment::DressForm& form, float y, int side) {
  const body::BodySurface& s = form.surface();
  float edge = 0;
  for (std::size_t v = 0; v < s.mesh.vertices.size(); ++v)
    if (std::abs(s.mesh.vertices[v].y() - y) < 5 && s.vertexParts[v] != body::BodyPart::Head)
      edge = side < 0 ? std::min(edge, s.mesh.vertices[v].x()) : std::max(edge, s.mesh.vertices[v].x());
  return edge;
}

// The top of the body (but its head) over x, in the front view: a shoulder's.
float shoulderTop(const garment::DressForm& form, float x) {
  const body::BodySurface& s = form.surface();
  float top = 0;
  for (std::size_t v = 0; v < s.mesh.vertices.size(); ++v)
    if (std::abs(s.mesh.vertices[v].x() - x) < 5 && s.vertexParts[v] != body::BodyPart::Head) top = std::max(top, s.mesh.vertices[v].y());
  return top;
}

struct SleeveLines {
  Polyline outer, inner, cuff;
};

// A sleeve: the outer side from the shoulder down to `end`, the inner from the armpit down to where
// a cuff square to the arm meets it, and the cuff.
SleeveLines sleeveLines(const garment::DressForm& form, const garment::FrontProfile& p, SketchSegment arm, float end, float clearance) {
  const garment::BodyLevels& b = form.levels();
  const int outward = arm == SketchSegment::LeftArm ? 1 : -1;
  const float armpit = b.armpits[arm == SketchSegment::LeftArm ? body::Left : body::Right];
  SleeveLines l;
  for (float y = armpit + 0.05f * b.stature; y > armpit + 20; y -= stepMm) l.outer.emplace_back(shoulderEdge(form, y, outward) + float(outward) * clearance, y);
  const Polyline down = side(p, arm, outward, armpit, end, clearance);
  l.outer.insert(l.outer.end(), down.begin(), down.end());
  // Square to the arm: along the perpendicular of its axis from the outer side's end.
  const Point2 axis = p.axisDirection(arm), across(-axis.y(), axis.x());
  const Point2 from = l.outer.back();
  for (float t = 0; t < 400; t += 2) {
    const Point2 q = from + t * (across.x() * float(outward) > 0 ? -across : across);
    const garment::Span* s = p.at(arm, q.y());
    if (s && (outward > 0 ? q.x() < s->lo - clearance : q.x() > s->hi + clearance)) {
      l.inner = side(p, arm, -outward, armpit - 15, q.y(), clearance);
      l.cuff = {from, q};
      break;
    }
  }
  return l;
}

Polyline reversed(Polyline line) {
  std::ranges::reverse(line);
  return line;
}

}  // namespace

IntendedOutline intendedOutline(SketchCategory category, const garment::DressForm& form) {
  const garment::FrontProfile p = garment::FrontProfile::of(form);
  const garment::BodyLevels& b = form.levels();
  const float h = b.stature, hips = b.crotch + 0.05f * h;
  IntendedOutline o;
  const auto trunk = [&](float top, float bottom, float clearance, float flare, float flareFrom) {
    for (int s : {-1, 1}) o.sides.push_back(side(p, SketchSegment::Trunk, s, top, bottom, clearance, flare, flareFrom));
    o.edges.push_back(across(o.sides[o.sides.size() - 2].back(), o.sides.back().back(), 10));
  };
  const auto sleeves = [&](float end, float clearance) {
    for (SketchSegment arm : {SketchSegment::RightArm, SketchSegment::LeftArm}) {
      SleeveLines l = sleeveLines(form, p, arm, end, clearance);
      o.edges.push_back(across(l.cuff.front(), l.cuff.back(), 0));
      o.sides.push_back(std::move(l.outer));
      o.sides.push_back(std::move(l.inner));
    }
  };
  switch (category) {
    case SketchCategory::Skirt: trunk(b.waist + 10, b.crotch - 0.17f * h, 12, 110, hips); break;
    case SketchCategory::Dress: {
      trunk(b.armpit - 0.025f * h, b.crotch - 0.2f * h, 15, 130, hips);
      const float top = b.armpit - 0.025f * h;
      o.edges.push_back(across(o.sides[0].front(), o.sides[1].front(), -15));  // a neckline across the bust
      // A strap over each shoulder: both its edges, from the neckline up to the shoulder's top.
      for (int s : {-1, 1}) {
        const float shoulder = std::abs(shoulderEdge(form, b.armpit + 0.05f * h, s));
        for (float f : {0.45f, 0.62f}) {
          const float x = float(s) * f * shoulder;
          o.straps.push_back({});
          for (float y = top + 5; y < shoulderTop(form, x) - 5; y += stepMm) o.straps.back().emplace_back(x, y);
        }
      }
      break;
    }
    case SketchCategory::Top:
      trunk(b.armpit - 10, hips, 20, 0, 0);
      sleeves(b.armpit - 0.09f * h, 20);
      o.oneStrokeSide = true;
      break;
    case SketchCategory::Coat:
      trunk(b.armpit - 10, b.crotch - 0.15f * h, 30, 60, b.waist);
      sleeves(b.wrist + 30, 25);
      break;
  }
  return o;
}

garment::Sketch handDrawn(SketchCategory category, const IntendedOutline& outline, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> unit(0, 1);
  std::normal_distribution<float> jitter(0, 0.4f);
  std::vector<Polyline> strokes;
  for (const Polyline& line : outline.sides) strokes.push_back(line);
  for (const Polyline& line : outline.edges) strokes.push_back(line);
  for (const Polyline& line : outline.straps) strokes.push_back(line);
  if (outline.oneStrokeSide && outline.sides.size() >= 6) {
    // The left sleeve's outer side, its cuff, its inner side back up, the trunk's side down.
    const Polyline& outer = outline.sides[4];
    const Polyline& inner = outline.sides[5];
    const Polyline& cuff = outline.edges[2];
    Polyline one = outer;
    one.insert(one.end(), cuff.begin(), cuff.end());
    const Polyline up = reversed(inner);
    one.insert(one.end(), up.begin(), up.end());
    one.insert(one.end(), outline.sides[1].begin(), outline.sides[1].end());
    std::erase_if(strokes, [&](const Polyline& s) { return s == outer || s == inner || s == cuff || s == outline.sides[1]; });
    strokes.push_back(std::move(one));
  }
  garment::Sketch sketch{category, {}};
  float clock = 0;
  for (Polyline& line : strokes) {
    if (unit(random) < 0.5f) std::ranges::reverse(line);
    // Uneven samples along the line, 2 to 9 mm apart, wobbling either side of it.
    Polyline drawn;
    const float phase = unit(random) * 6.3f, wave = 0.004f + 0.004f * unit(random);
    float walked = 0;
    for (std::size_t i = 1; i < line.size(); ++i) {
      const Point2 a = line[i - 1], d = line[i] - a;
      const float l = d.norm();
      if (l <= 0) continue;
      const Point2 normal(-d.y() / l, d.x() / l);
      for (float t = 0; t < l; t += 2 + 7 * unit(random)) {
        const float wobble = 1.2f * std::sin(phase + wave * (walked + t) * 2 * std::numbers::pi_v<float>) + jitter(random);
        drawn.push_back(a + d * (t / l) + wobble * normal);
      }
      walked += l;
    }
    drawn.push_back(line.back());
    // Overshoot past the end, with a little hook.
    const Point2 tangent = (line.back() - line[line.size() - 2]).normalized(), hook(-tangent.y(), tangent.x());
    for (int k = 1; k <= 4; ++k) drawn.push_back(line.back() + float(2 * k) * tangent + (k > 2 ? float(2 * (k - 2)) : 0.0f) * hook);
    // A long line is drawn in two strokes with a gap between them.
    std::vector<Polyline> pieces{drawn};
    if (walked > 400 && unit(random) < 0.6f) {
      const std::size_t cut = std::size_t(float(drawn.size()) * (0.35f + 0.3f * unit(random)));
      const std::size_t gap = std::max<std::size_t>(3, drawn.size() / 30);
      pieces = {Polyline(drawn.begin(), drawn.begin() + long(cut)), Polyline(drawn.begin() + long(std::min(cut + gap, drawn.size() - 2)), drawn.end())};
    }
    for (Polyline& piece : pieces) {
      garment::Stroke stroke{std::move(piece), {}, {}};
      for (std::size_t i = 0; i < stroke.points.size(); ++i) {
        clock += 4 + 8 * unit(random);
        stroke.times.push_back(clock);
        stroke.pressures.push_back(0.3f + 0.5f * unit(random));
      }
      sketch.strokes.push_back(std::move(stroke));
    }
  }
  std::shuffle(sketch.strokes.begin(), sketch.strokes.end(), random);
  return sketch;
}

}  // namespace scanstation::test
