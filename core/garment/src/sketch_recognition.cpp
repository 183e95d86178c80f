#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numbers>
#include <ranges>

#include "scanstation/garment/front_profile.hpp"
#include "scanstation/garment/sketch_outline.hpp"

namespace scanstation::garment {

using body::Point2;

namespace {

constexpr float strokeStepMm = 5;        // strokes are resampled this far apart, whatever the device gave
constexpr int cornerWindow = 4;          // samples each side of a point when its turn is measured
constexpr float cornerTurn = std::numbers::pi_v<float> * 40 / 180;
constexpr float shortestPieceMm = 30;    // shorter pieces are hooks and overshoots at corners
constexpr float dotMm = 15;              // a stroke shorter than this is a tap
constexpr std::size_t scribblePieces = 8;  // a stroke cut into more is a scribble
constexpr float farthestMm = 250;        // from the body, for a piece to belong to it
constexpr float alongWithin = std::numbers::pi_v<float> * 45 / 180;  // of a segment's axis, for a side
constexpr float sameAxisWithin = std::numbers::pi_v<float> * 30 / 180;  // for a side to prefer that segment
constexpr float gridMm = 5;              // grouped pieces are sampled this often along the curve
constexpr float longestSketchMm = 500000;  // all strokes together, 100,000 samples: a coat's outline is about 5 m

// Control points as garment.json keeps them, to a hundredth of a millimetre: an outline edited
// in memory and one read back after a restart are the same outline.
Point2 roundedToStored(const Point2& p) { return {std::round(p.x() * 100) / 100, std::round(p.y() * 100) / 100}; }

struct Piece {
  std::size_t stroke = 0;
  std::vector<Point2> points;
};

float lengthOf(const std::vector<Point2>& line) {
  float l = 0;
  for (std::size_t i = 1; i < line.size(); ++i) l += (line[i] - line[i - 1]).norm();
  return l;
}

// The stroke's points at least `minimum` apart: a dense, jittery stroke (a pen digitiser's)
// would otherwise measure many times its length.
std::vector<Point2> thinned(const std::vector<Point2>& input, float minimum) {
  std::vector<Point2> points;
  for (const Point2& p : input)
    if (points.empty() || (p - points.back()).norm() >= minimum) points.push_back(p);
  return points;
}

// Evenly spaced along a thinned stroke.
std::vector<Point2> resampled(const std::vector<Point2>& points, float step) {
  std::vector<Point2> out;
  if (points.empty()) return out;
  out.push_back(points.front());
  float carried = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Point2 a = points[i - 1], d = points[i] - a;
    const float l = d.norm();
    float at = step - carried;
    while (at <= l) {
      out.push_back(a + d * (at / l));
      at += step;
    }
    carried = l - (at - step);
  }
  if ((out.back() - points.back()).norm() > 0.25f * step) out.push_back(points.back());
  return out;
}

// Cuts a resampled stroke where it turns sharply (the armpit, a cuff's corner), at each run of
// sharp turns' sharpest point.
std::vector<std::vector<Point2>> splitAtCorners(const std::vector<Point2>& line) {
  const int n = int(line.size());
  std::vector<float> turn(std::size_t(n), 0.0f);
  for (int i = cornerWindow; i + cornerWindow < n; ++i) {
    const Point2 a = line[std::size_t(i)] - line[std::size_t(i - cornerWindow)], b = line[std::size_t(i + cornerWindow)] - line[std::size_t(i)];
    if (a.norm() > 0 && b.norm() > 0) turn[std::size_t(i)] = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0f, 1.0f));
  }
  std::vector<std::vector<Point2>> pieces(1);
  for (int i = 0; i < n; ++i) {
    pieces.back().push_back(line[std::size_t(i)]);
    const float t = turn[std::size_t(i)];
    const bool peak = t > cornerTurn && t >= turn[std::size_t(std::max(i - 1, 0))] && t > turn[std::size_t(std::min(i + 1, n - 1))];
    if (peak) pieces.push_back({line[std::size_t(i)]});
  }
  return pieces;
}

// The direction (unit) the points spread along most.
Point2 majorAxis(const std::vector<Point2>& points) {
  Point2 mean = Point2::Zero();
  for (const Point2& p : points) mean += p;
  mean /= float(points.size());
  float xx = 0, xy = 0, yy = 0;
  for (const Point2& p : points) {
    const Point2 d = p - mean;
    xx += d.x() * d.x(), xy += d.x() * d.y(), yy += d.y() * d.y();
  }
  const float angle = 0.5f * std::atan2(2 * xy, xx - yy);
  return {std::cos(angle), std::sin(angle)};
}

// Mean distance of the piece's points to the segment, over the points at heights where it is;
// none when fewer than half are.
std::optional<float> distanceTo(const FrontProfile& body, SketchSegment segment, const std::vector<Point2>& points) {
  float sum = 0;
  std::size_t counted = 0;
  for (const Point2& p : points)
    if (const Span* s = body.at(segment, p.y())) sum += s->distance(p.x()), ++counted;
  if (2 * counted < points.size()) return std::nullopt;
  return sum / float(counted);
}

float insideFraction(const FrontProfile& body, SketchSegment segment, const std::vector<Point2>& points) {
  std::size_t inside = 0;
  for (const Point2& p : points)
    if (const Span* s = body.at(segment, p.y()); s && s->contains(p.x())) ++inside;
  return float(inside) / float(points.size());
}

struct Group {
  std::vector<const Piece*> pieces;
};

// The pieces of one side (x along y) or one edge (y along x) as one sequence of points: on a grid
// along the independent axis, the mean of where each piece crosses it, the pieces averaged where
// they overlap; gaps between them are left for the spline to bridge.
std::vector<Point2> merged(const Group& group, bool side) {
  const auto along = [&](const Point2& p) { return side ? p.y() : p.x(); };
  const auto across = [&](const Point2& p) { return side ? p.x() : p.y(); };
  std::map<long, std::pair<float, int>> grid;  // cell -> sum of the pieces' means, pieces
  for (const Piece* piece : group.pieces) {
    std::map<long, std::pair<float, int>> own;
    for (std::size_t i = 1; i < piece->points.size(); ++i) {
      const Point2 a = piece->points[i - 1], b = piece->points[i];
      const float lo = std::min(along(a), along(b)), hi = std::max(along(a), along(b));
      for (long c = long(std::ceil(lo / gridMm)); float(c) * gridMm <= hi; ++c) {
        const float t = hi > lo ? (float(c) * gridMm - along(a)) / (along(b) - along(a)) : 0.0f;
        auto& [sum, count] = own[c];
        sum += across(a) + t * (across(b) - across(a)), ++count;
      }
    }
    for (const auto& [c, value] : own) {
      auto& [sum, count] = grid[c];
      sum += value.first / float(value.second), ++count;
    }
  }
  std::vector<Point2> out;
  for (const auto& [c, value] : grid) {
    const float a = float(c) * gridMm, b = value.first / float(value.second);
    out.push_back(side ? Point2(b, a) : Point2(a, b));
  }
  if (side) std::ranges::reverse(out);  // sides run top to bottom, edges left to right
  return out;
}

class Recogniser {
 public:
  Recogniser(const Sketch& sketch, const DressForm& form) : sketch_(sketch), form_(form), body_(FrontProfile::of(form)) {}

  Result<SketchOutline> run() {
    SketchOutline outline;
    outline.category = sketch_.category;
    notes_ = &outline.notes;
    std::vector<std::vector<Point2>> strokes;
    float length = 0;
    for (const Stroke& s : sketch_.strokes) {
      strokes.push_back(thinned(s.points, 0.25f * strokeStepMm));
      length += lengthOf(strokes.back());
    }
    // Checked before resampling: the frame's diagonal drawn back and forth would be billions of samples.
    if (length > longestSketchMm)
      return fail(ErrorCode::InvalidInput, fmt::format("the strokes are {:.0f} m long in all: no garment's outline is longer than {:.0f} m",
                                                       length / 1000, longestSketchMm / 1000));
    for (std::size_t s = 0; s < strokes.size(); ++s) cut(s, strokes[s]);
    for (const Piece& piece : pieces_) place(piece);
    giveShouldersToSleeves();
    // An edge across the trunk is its top when above the middle of what its sides span.
    float sidesLow = 1e30f, sidesHigh = -1e30f;
    for (const auto& [key, group] : groups_)
      if (key.first == SketchSegment::Trunk && (key.second == CurveRole::LowSide || key.second == CurveRole::HighSide))
        for (const Piece* p : group.pieces)
          for (const Point2& q : p->points) sidesLow = std::min(sidesLow, q.y()), sidesHigh = std::max(sidesHigh, q.y());
    if (sidesLow > sidesHigh) return fail(ErrorCode::InvalidInput, nothingMessage());
    for (auto& [segment, piece] : edges_) {
      const float y = meanY(piece->points);
      const CurveRole role = segment == SketchSegment::Trunk && y > 0.5f * (sidesLow + sidesHigh) ? CurveRole::TopEdge : CurveRole::BottomEdge;
      groups_[{segment, role}].pieces.push_back(piece);
    }
    separateStraps();
    std::ranges::sort(straps_, {}, [](const Piece* p) { return p->points.front().x() + p->points.back().x(); });  // left to right, however drawn
    for (const Piece* strap : straps_) {
      std::vector<Point2> up = strap->points;  // from the top edge up, however drawn
      if (up.front().y() > up.back().y()) std::ranges::reverse(up);
      if (auto spline = fitCardinalSpline(up, controlSpacingMm))
        outline.curves.push_back({SketchSegment::Trunk, CurveRole::Strap, true, std::move(*spline)});
    }
    for (const auto& [key, group] : groups_) {
      const bool side = key.second == CurveRole::LowSide || key.second == CurveRole::HighSide;
      auto spline = fitCardinalSpline(merged(group, side), controlSpacingMm);
      if (!spline) {
        notes_->push_back(fmt::format("the {} {} is too short to fit a curve to, and is left out", segmentName(key.first), roleName(key.second)));
        continue;
      }
      // Edges cross the body by what they are; a side lies on it when most of a piece of it does.
      const bool inner = !side || std::ranges::any_of(group.pieces, [&](const Piece* p) { return insideFraction(body_, key.first, p->points) > 0.5f; });
      outline.curves.push_back({key.first, key.second, inner, std::move(*spline)});
    }
    for (SketchCurve& c : outline.curves)
      for (Point2& p : c.spline.controls) p = roundedToStored(p);
    return outline;
  }

 private:
  static float meanY(const std::vector<Point2>& points) {
    float y = 0;
    for (const Point2& p : points) y += p.y();
    return y / float(points.size());
  }

  std::string nothingMessage() const {
    std::string m = "the sketch has no side of the garment's body: draw its outline down both sides of the body";
    for (const std::string& note : *notes_) m += "; " + note;
    return m;
  }

  void cut(std::size_t s, const std::vector<Point2>& stroke) {
    const std::vector<Point2> line = resampled(stroke, strokeStepMm);
    if (lengthOf(line) < dotMm) {
      notes_->push_back(fmt::format("stroke {} is a dot, not a line", s));
      return;
    }
    std::vector<std::vector<Point2>> parts = splitAtCorners(line);
    if (parts.size() > scribblePieces) {
      notes_->push_back(fmt::format("stroke {} turns {} times: a scribble, not an outline", s, parts.size() - 1));
      return;
    }
    for (std::vector<Point2>& part : parts) {
      const float length = lengthOf(part);
      if (length < shortestPieceMm) continue;
      if ((part.front() - part.back()).norm() < 0.2f * length) {
        notes_->push_back(fmt::format("stroke {} closes on itself: a loop, not an outline", s));
        continue;
      }
      pieces_.push_back({s, std::move(part)});
    }
  }

  // The segment nearest to the piece (6.3.1); a side of it if the piece runs along its axis, an
  // edge across it otherwise.
  void place(const Piece& piece) {
    const std::vector<SketchSegment> candidates = sketch_.category == SketchCategory::Skirt
                                                      ? std::vector{SketchSegment::Trunk}
                                                      : std::vector{SketchSegment::Trunk, SketchSegment::LeftArm, SketchSegment::RightArm};
    // A piece running along a segment's axis is a side of the nearest such segment (an arm's inner
    // side passes close to the trunk, but slants as the arm does); any other, of the nearest.
    const Point2 direction = majorAxis(piece.points);
    std::optional<SketchSegment> best;
    for (bool alongOnly : {true, false}) {
      float bestDistance = farthestMm;
      for (SketchSegment segment : candidates) {
        if (alongOnly && std::abs(direction.dot(body_.axisDirection(segment))) < std::cos(sameAxisWithin)) continue;
        if (auto d = distanceTo(body_, segment, piece.points); d && *d < bestDistance) best = segment, bestDistance = *d;
      }
      if (best) break;
    }
    if (!best) {
      notes_->push_back(fmt::format("stroke {} passes nowhere near the body", piece.stroke));
      return;
    }
    if (std::abs(direction.dot(body_.axisDirection(*best))) < std::cos(alongWithin)) {
      edges_.emplace_back(*best, &piece);
      return;
    }
    float offset = 0;
    for (const Point2& p : piece.points) offset += p.x() - body_.axisX(*best, p.y());
    Group& g = groups_[{*best, offset < 0 ? CurveRole::LowSide : CurveRole::HighSide}];
    g.pieces.push_back(&piece);
  }

  // Without sleeves, trunk sides drawn on the body from the top edge up are a strap's edges.
  void separateStraps() {
    if (groups_.contains({SketchSegment::LeftArm, CurveRole::LowSide}) || groups_.contains({SketchSegment::LeftArm, CurveRole::HighSide}) ||
        groups_.contains({SketchSegment::RightArm, CurveRole::LowSide}) || groups_.contains({SketchSegment::RightArm, CurveRole::HighSide}))
      return;
    const auto top = groups_.find({SketchSegment::Trunk, CurveRole::TopEdge});
    if (top == groups_.end()) return;
    float topY = 0;
    for (const Piece* p : top->second.pieces) topY += meanY(p->points) / float(top->second.pieces.size());
    for (CurveRole role : {CurveRole::LowSide, CurveRole::HighSide}) {
      auto side = groups_.find({SketchSegment::Trunk, role});
      if (side == groups_.end()) continue;
      std::erase_if(side->second.pieces, [&](const Piece* p) {
        const float lowest = std::ranges::min(p->points | std::views::transform([](const Point2& q) { return q.y(); }));
        if (lowest < topY - 30 || insideFraction(body_, SketchSegment::Trunk, p->points) <= 0.5f) return false;
        straps_.push_back(p);
        return true;
      });
      if (side->second.pieces.empty()) groups_.erase(side);
    }
  }

  // A trunk side drawn over the shoulder, above the armpit, where that side has a sleeve, is the
  // sleeve's outer side: the arm joins the trunk there.
  void giveShouldersToSleeves() {
    for (auto [arm, outer, armpit] : {std::tuple{SketchSegment::LeftArm, CurveRole::HighSide, form_.levels().armpits[body::Left]},
                                      std::tuple{SketchSegment::RightArm, CurveRole::LowSide, form_.levels().armpits[body::Right]}}) {
      if (!groups_.contains({arm, CurveRole::LowSide}) && !groups_.contains({arm, CurveRole::HighSide})) continue;
      auto trunk = groups_.find({SketchSegment::Trunk, outer});
      if (trunk == groups_.end()) continue;
      Group& sleeve = groups_[{arm, outer}];
      std::erase_if(trunk->second.pieces, [&](const Piece* p) {
        if (meanY(p->points) <= armpit) return false;
        sleeve.pieces.push_back(p);
        return true;
      });
      if (trunk->second.pieces.empty()) groups_.erase(trunk);
    }
  }

  const Sketch& sketch_;
  const DressForm& form_;
  FrontProfile body_;
  std::vector<std::string>* notes_ = nullptr;
  std::vector<Piece> pieces_;
  std::map<std::pair<SketchSegment, CurveRole>, Group> groups_;
  std::vector<std::pair<SketchSegment, const Piece*>> edges_;
  std::vector<const Piece*> straps_;
};

}  // namespace

std::string_view segmentName(SketchSegment segment) {
  switch (segment) {
    case SketchSegment::Trunk: return "trunk";
    case SketchSegment::LeftArm: return "left_arm";
    case SketchSegment::RightArm: return "right_arm";
  }
  return "?";
}

std::string_view roleName(CurveRole role) {
  switch (role) {
    case CurveRole::LowSide: return "low_side";
    case CurveRole::HighSide: return "high_side";
    case CurveRole::BottomEdge: return "bottom_edge";
    case CurveRole::TopEdge: return "top_edge";
    case CurveRole::Strap: return "strap";
  }
  return "?";
}

Result<SketchOutline> recogniseSketch(const Sketch& sketch, const DressForm& form) { return Recogniser(sketch, form).run(); }

Status moveControlPoint(SketchOutline& outline, const ControlPointMove& move) {
  if (move.curve >= outline.curves.size())
    return fail(ErrorCode::InvalidInput, fmt::format("curve {} does not exist: the outline has {} curves", move.curve, outline.curves.size()));
  std::vector<Point2>& controls = outline.curves[move.curve].spline.controls;
  if (move.point >= controls.size())
    return fail(ErrorCode::InvalidInput, fmt::format("curve {} has no control point {}: it has {}", move.curve, move.point, controls.size()));
  if (!move.to.allFinite() || move.to.cwiseAbs().maxCoeff() > maxSketchCoordinateMm)
    return fail(ErrorCode::InvalidInput,
                fmt::format("control point {}:{} cannot move to ({}, {}): outside the sketch's frame", move.curve, move.point, move.to.x(), move.to.y()));
  controls[move.point] = roundedToStored(move.to);
  return {};
}

std::optional<float> sideAt(const std::vector<Point2>& line, CurveRole role, float y) {
  std::optional<float> out;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Point2 a = line[i - 1], b = line[i];
    if ((a.y() - y) * (b.y() - y) > 0 || a.y() == b.y()) continue;
    const float x = a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
    out = !out ? x : role == CurveRole::LowSide ? std::min(*out, x) : std::max(*out, x);
  }
  return out;
}

std::optional<float> edgeHeight(const std::vector<Point2>& line, float xLow, float xHigh) {
  float sum = 0, weight = 0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Point2 m = 0.5f * (line[i - 1] + line[i]);
    if (m.x() < xLow || m.x() > xHigh) continue;
    const float w = (line[i] - line[i - 1]).norm();
    sum += w * m.y(), weight += w;
  }
  if (weight <= 0) return std::nullopt;
  return sum / weight;
}

}  // namespace scanstation::garment
