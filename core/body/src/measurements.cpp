#include "scanstation/body/measurements.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <optional>

namespace scanstation::body {

const Girth* Measurements::girth(std::string_view name) const {
  for (const Girth& g : girths)
    if (g.name == name) return &g;
  return nullptr;
}
const Length* Measurements::length(std::string_view name) const {
  for (const Length& l : lengths)
    if (l.name == name) return &l;
  return nullptr;
}
const Landmark* Measurements::landmark(std::string_view name) const {
  for (const Landmark& l : landmarks)
    if (l.name == name) return &l;
  return nullptr;
}

namespace {

// A point inside a section: its centroid when that is inside (nearly always), else a point just
// inside its first edge.
Point2 pointInside(const Contour& contour) {
  const Point2 centroid = areaCentroid(contour.points);
  if (contains(contour.points, centroid)) return centroid;
  const Point2 a = contour.points[0], b = contour.points[1 % contour.size()];
  const Point2 along = (b - a).normalized();
  return 0.5f * (a + b) + 0.5f * Point2(-along.y(), along.x());
}

std::optional<std::size_t> containing(const std::vector<Contour>& contours, const Point2& q) {
  for (std::size_t c = 0; c < contours.size(); ++c)
    if (contains(contours[c].points, q)) return c;
  return std::nullopt;
}

Eigen::Vector3f horizontalToWorld(const Point2& q, float y) { return {q.y(), y, q.x()}; }

// The midpoint of the closest pair of points of two contours: the middle of the gap between them.
Point2 midpointBetween(const Contour& a, const Contour& b) {
  Point2 pa = a.points[0], pb = b.points[0];
  float best = std::numeric_limits<float>::infinity();
  for (const Point2& p : a.points)
    for (const Point2& q : b.points)
      if ((p - q).squaredNorm() < best) {
        best = (p - q).squaredNorm();
        pa = p;
        pb = q;
      }
  return 0.5f * (pa + pb);
}

// A limb's or the trunk's skeleton: its section centroids and the distance along them.
struct Chain {
  std::vector<Eigen::Vector3f> centres;
  std::vector<float> along;
  std::vector<ContourRef> refs;

  float length() const { return along.empty() ? 0 : along.back(); }
  Eigen::Vector3f at(float s) const {
    s = std::clamp(s, 0.0f, length());
    const std::size_t i = std::size_t(std::upper_bound(along.begin(), along.end(), s) - along.begin());
    if (i == 0) return centres.front();
    if (i >= along.size()) return centres.back();
    const float t = (s - along[i - 1]) / std::max(along[i] - along[i - 1], 1e-6f);
    return centres[i - 1] + t * (centres[i] - centres[i - 1]);
  }
  // The principal direction of the centres within `window` of s, pointing up.
  Eigen::Vector3f axis(float s, float window) const {
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    int n = 0;
    for (std::size_t i = 0; i < centres.size(); ++i)
      if (std::abs(along[i] - s) <= window) {
        mean += centres[i];
        ++n;
      }
    if (n < 3) return Eigen::Vector3f::UnitY();
    mean /= float(n);
    Eigen::Matrix3f scatter = Eigen::Matrix3f::Zero();
    for (std::size_t i = 0; i < centres.size(); ++i)
      if (std::abs(along[i] - s) <= window) scatter += (centres[i] - mean) * (centres[i] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> solver(scatter);
    Eigen::Vector3f direction = solver.eigenvectors().col(2);
    return direction.y() < 0 ? Eigen::Vector3f(-direction) : direction;
  }
};

class Measurer {
 public:
  Measurer(const SliceStack& stack, const Segmentation& seg, const SurfaceSections& surface)
      : stack_(stack), seg_(seg), surface_(surface), height_(seg.stature()) {}

  Result<Measurements> run() {
    Measurements m;
    m.stature = height_;
    const Chain trunk = chainOf(seg_.trunk);
    const std::array<Chain, 2> arms{chainOf(seg_.arms[Left], true), chainOf(seg_.arms[Right], true)};
    const std::array<Chain, 2> legs{chainOf(seg_.legs[Left], true), chainOf(seg_.legs[Right], true)};

    // Torso girths: extremes of the trunk's horizontal sections in their feature regions.
    const float armpit = std::min(seg_.armpitY[Left], seg_.armpitY[Right]);
    const float floor = seg_.floorY, H = height_;
    if (Status s = horizontalGirth(m, "neck", BodyPart::Head, seg_.trunk, seg_.neckY, seg_.neckY, false); !s) return fail(s.error());
    // The chest: the largest girth under the armpits, with the tape a hand's breadth (0.02 H) below
    // the armpit's top, where neither a scan's unseen armpit nor the arm's joining moves it.
    if (Status s = horizontalGirth(m, "chest", BodyPart::Torso, seg_.trunk, armpit - 0.09f * H, armpit - 0.02f * H, true); !s) return fail(s.error());
    if (Status s = horizontalGirth(m, "waist", BodyPart::Torso, seg_.trunk, seg_.crotchY + 0.1f * H, armpit - 0.1f * H, false); !s) return fail(s.error());
    if (Status s = horizontalGirth(m, "hip", BodyPart::Torso, seg_.trunk, seg_.crotchY + stack_.spacing, seg_.crotchY + 0.12f * H, true); !s) return fail(s.error());

    // Limb girths, on planes across the limb's skeleton.
    const char* sideName[2] = {"left", "right"};
    for (Side side : {Left, Right}) {
      const Chain& leg = legs[side];
      const Chain& arm = arms[side];
      const BodyPart legPart = side == Left ? BodyPart::LeftLeg : BodyPart::RightLeg;
      const BodyPart armPart = side == Left ? BodyPart::LeftArm : BodyPart::RightArm;
      // Thigh: the largest just below the crotch; ankle: the smallest above the foot, horizontal
      // (the shin's axis, read above it, would tilt the plane into the heel).
      if (Status s = limbGirth(m, fmt::format("{}_thigh", sideName[side]), legPart, leg, alongAtHeight(leg, seg_.crotchY - 0.05f * H),
                               alongAtHeight(leg, seg_.crotchY - 0.02f * H), true);
          !s)
        return fail(s.error());
      if (Status s = ankleGirth(m, fmt::format("{}_ankle", sideName[side]), legPart, leg, floor + 0.035f * H, floor + 0.12f * H); !s)
        return fail(s.error());
      // Upper arm: 0.07 H below the armpit along the arm; wrist: the smallest 0.085 to 0.2 H
      // from the fingertips.
      const float upper = arm.length() - 0.07f * H;
      if (Status s = limbGirth(m, fmt::format("{}_upper_arm", sideName[side]), armPart, arm, upper, upper, true); !s)
        return fail(s.error());
      if (Status s = limbGirth(m, fmt::format("{}_wrist", sideName[side]), armPart, arm, 0.085f * H, 0.2f * H, false,
                               std::pair{0.15f * H, 0.28f * H});
          !s)
        return fail(s.error());
    }

    // Lengths.
    m.lengths.push_back({"stature", H, {{0, floor, 0}, {0, seg_.crownY, 0}}});
    m.lengths.push_back({"inseam", seg_.crotchY - floor, {crotchPoint(), {crotchPoint().x(), floor, crotchPoint().z()}}});
    const std::array<Eigen::Vector3f, 2> shoulders{shoulderPoint(Left), shoulderPoint(Right)};
    m.lengths.push_back({"shoulder_width", (shoulders[Left] - shoulders[Right]).norm(), {shoulders[Left], shoulders[Right]}});
    for (Side side : {Left, Right}) {
      const Girth* wrist = m.girth(fmt::format("{}_wrist", sideName[side]));
      const Chain& arm = arms[side];
      // Shoulder point to the top of the arm's skeleton (level with the armpit), then straight to
      // the wrist: the arm hangs straight in the scanning pose.
      const Eigen::Vector3f top = arm.centres.back();
      const float length = (top - shoulders[side]).norm() + (wrist->point - top).norm();
      m.lengths.push_back({fmt::format("{}_arm_length", sideName[side]), length, {shoulders[side], top, wrist->point}});
    }

    // Landmarks (thesis table 3).
    const Girth& neck = *m.girth("neck");
    const Girth& waist = *m.girth("waist");
    m.landmarks.push_back({"neck", neck.point});
    m.landmarks.push_back({"waist", waist.point});
    m.landmarks.push_back({"crotch", crotchPoint()});
    for (Side side : {Left, Right}) {
      const std::string s = sideName[side];
      m.landmarks.push_back({s + "_nipple", extremeTrunkPoint(side, armpit - 0.1f * H, armpit - stack_.spacing, true)});
      m.landmarks.push_back({s + "_scapula", extremeTrunkPoint(side, armpit - 0.1f * H, armpit - stack_.spacing, false)});
      m.landmarks.push_back({s + "_hip", extremeTrunkPoint(side, seg_.crotchY + stack_.spacing, seg_.crotchY + 0.12f * H, false)});
      m.landmarks.push_back({s + "_wrist", m.girth(s + "_wrist")->point});
      m.landmarks.push_back({s + "_ankle", m.girth(s + "_ankle")->point});
      m.landmarks.push_back({s + "_shoulder", shoulders[side]});
      m.landmarks.push_back({s + "_armpit", armpitPoint(side)});
    }
    m.landmarks.push_back({"crown", {trunk.centres.back().x(), seg_.crownY, trunk.centres.back().z()}});

    // The reference skeleton (5.4.2): section centroids per part.
    m.skeleton.push_back({BodyPart::Torso, trunk.centres});
    for (Side side : {Left, Right}) {
      m.skeleton.push_back({side == Left ? BodyPart::LeftArm : BodyPart::RightArm, arms[side].centres});
      m.skeleton.push_back({side == Left ? BodyPart::LeftLeg : BodyPart::RightLeg, legs[side].centres});
    }
    return m;
  }

 private:
  const Contour& contourOf(const ContourRef& r) const { return stack_.slices[r.slice].contours[r.contour]; }

  // The trunk's distance runs along its centroids. A limb's runs along its axis (the centroids'
  // principal direction): in the hand, the biggest section per slice jumps between fingers, and
  // a path through those centroids would zig-zag and put the wrist too far up the arm.
  Chain chainOf(const std::vector<ContourRef>& refs, bool limb = false) const {
    Chain chain;
    for (const ContourRef& r : refs) {
      const Eigen::Vector3f c = horizontalToWorld(areaCentroid(contourOf(r).points), stack_.slices[r.slice].y);
      chain.along.push_back(chain.centres.empty() ? 0 : chain.along.back() + (c - chain.centres.back()).norm());
      chain.centres.push_back(c);
      chain.refs.push_back(r);
    }
    if (!limb || chain.centres.size() < 3) return chain;
    Eigen::Vector3f axis = chain.axis(0.5f * chain.length(), chain.length());
    if (axis.dot(chain.centres.back() - chain.centres.front()) < 0) axis = -axis;
    std::vector<std::size_t> order(chain.centres.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    const Eigen::Vector3f origin = chain.centres.front();
    auto projection = [&](std::size_t i) { return axis.dot(chain.centres[i] - origin); };
    std::ranges::stable_sort(order, {}, projection);
    Chain sorted;
    const float base = projection(order.front());
    for (std::size_t i : order) {
      sorted.centres.push_back(chain.centres[i]);
      sorted.refs.push_back(chain.refs[i]);
      sorted.along.push_back(projection(i) - base);
    }
    return sorted;
  }

  static float alongAtHeight(const Chain& chain, float y) {
    for (std::size_t i = 0; i < chain.centres.size(); ++i)
      if (chain.centres[i].y() >= y) return chain.along[i];
    return chain.length();
  }


  // `axisFrom`..`axisTo` (along the chain) is where the limb's axis is read: a hand's fingers or a
  // foot would tilt an axis read at the wrist or the ankle itself.
  Status limbGirth(Measurements& m, std::string name, BodyPart part, const Chain& chain, float from, float to, bool largest,
                   std::optional<std::pair<float, float>> axisSpan = std::nullopt) const {
    // Where the axis is read, the limb is whole: a section much thinner than it there is a finger,
    // a toe or a scrap, not the wrist or ankle.
    float minimumTape = 0;
    if (axisSpan) {
      const float s = 0.5f * (axisSpan->first + axisSpan->second);
      const PlaneGirth reference = girthInPlane(surface_, SectionPlane::through(chain.at(s), chain.axis(s, 0.5f * (axisSpan->second - axisSpan->first))), limbReach);
      if (reference.found) minimumTape = 0.5f * reference.tape;
    }
    std::vector<Girth> sections;  // along the limb, every spacing
    for (float s = std::min(from, to); s <= std::max(from, to) + 1e-3f; s += stack_.spacing) {
      const Eigen::Vector3f axis = axisSpan ? chain.axis(0.5f * (axisSpan->first + axisSpan->second),
                                                         0.5f * (axisSpan->second - axisSpan->first))
                                            : chain.axis(s, 0.03f * height_);
      const SectionPlane plane = SectionPlane::through(chain.at(s), axis);
      const PlaneGirth g = girthInPlane(surface_, plane, limbReach);
      if (g.found && g.tape >= minimumTape) sections.push_back(Girth{name, g.tape, g.contour, part, plane.origin, plane.normal, g.bridged});
    }
    // The extreme of the running median of three: one section cut short by missing data (or
    // swollen by a bad bridge) is not the limb's girth; the section reported is the median one.
    std::optional<Girth> best;
    for (std::size_t i = 0; i < sections.size(); ++i) {
      std::array<const Girth*, 3> window{&sections[i == 0 ? i : i - 1], &sections[i], &sections[std::min(i + 1, sections.size() - 1)]};
      std::ranges::sort(window, {}, &Girth::value);
      const Girth& median = *window[1];
      if (!best || (largest ? median.value > best->value : median.value < best->value)) best = median;
    }
    if (!best) return fail(ErrorCode::InvalidInput, fmt::format("no section across the limb found for the {} girth", name));
    m.girths.push_back(*best);
    return {};
  }

  // The largest (or smallest) horizontal section of `refs` between two heights, ignoring those
  // with a tape under `minimumTape`.
  Status horizontalGirth(Measurements& m, std::string name, BodyPart part, const std::vector<ContourRef>& refs, float low,
                         float high, bool largest, float minimumTape = 0) const {
    std::optional<Girth> best;
    for (const ContourRef& r : refs) {
      const float y = stack_.slices[r.slice].y;
      if (y < low || y > high) continue;
      const Contour& c = contourOf(r);
      const float tape = tapeLength(c.points);
      if (tape < minimumTape) continue;
      if (!best || (largest ? tape > best->value : tape < best->value))
        best = Girth{name, tape, perimeter(c.points), part, horizontalToWorld(pointInside(c), y), Eigen::Vector3f::UnitY(), c.bridgedFraction()};
    }
    if (!best) return fail(ErrorCode::InvalidInput, fmt::format("no {} section found between {:.0f} and {:.0f} mm", name, low, high));
    m.girths.push_back(*best);
    return {};
  }

  // The ankle: the smallest horizontal leg section above the foot. One much thinner than the
  // shin's just above is a piece of one, not the ankle.
  Status ankleGirth(Measurements& m, std::string name, BodyPart part, const Chain& leg, float low, float high) const {
    float shin = 0;
    for (const ContourRef& r : leg.refs)
      if (stack_.slices[r.slice].y <= high) shin = tapeLength(contourOf(r).points);
    return horizontalGirth(m, std::move(name), part, leg.refs, low, high, false, 0.7f * shin);
  }

  // The top of the gap between the legs.
  Eigen::Vector3f crotchPoint() const {
    const Point2 gap = midpointBetween(contourOf(seg_.legs[Left].back()), contourOf(seg_.legs[Right].back()));
    return horizontalToWorld(gap, seg_.crotchY);
  }

  // The top of the gap between an arm and the torso.
  Eigen::Vector3f armpitPoint(Side side) const {
    const ContourRef& top = seg_.arms[side].back();
    const Contour& arm = contourOf(top);
    Point2 gap = arm.points[0];
    for (const ContourRef& r : seg_.trunk)
      if (r.slice == top.slice) gap = midpointBetween(arm, contourOf(r));
    return horizontalToWorld(gap, seg_.armpitY[side]);
  }

  // Front-most (or back-most) point of the trunk on one side between two heights.
  Eigen::Vector3f extremeTrunkPoint(Side side, float low, float high, bool front) const {
    const float midX = seg_.trunk.empty() ? 0 : areaCentroid(contourOf(seg_.trunk.front()).points).y();
    Eigen::Vector3f best(0, 0.5f * (low + high), 0);
    float bestZ = front ? -1e30f : 1e30f;
    for (const ContourRef& r : seg_.trunk) {
      const float y = stack_.slices[r.slice].y;
      if (y < low || y > high) continue;
      for (const Point2& q : contourOf(r).points) {
        const bool onSide = side == Left ? q.y() > midX + 20 : q.y() < midX - 20;
        if (onSide && (front ? q.x() > bestZ : q.x() < bestZ)) {
          bestZ = q.x();
          best = horizontalToWorld(q, y);
        }
      }
    }
    return best;
  }

  // The acromion, read off the front silhouette of the trunk above the armpit: walking down from
  // the neck, the shoulder line widens fast (a shallow slope); where it turns into the arm and
  // widens no faster than it falls (40 degrees), the shoulder ends.
  Eigen::Vector3f shoulderPoint(Side side) const {
    std::vector<std::pair<float, Point2>> edge;  // per trunk slice from the neck down: y, lateral point
    for (std::size_t i = seg_.trunk.size(); i-- > 0;) {
      const ContourRef& r = seg_.trunk[i];
      const float y = stack_.slices[r.slice].y;
      if (y > seg_.neckY) continue;
      if (y < seg_.armpitY[side]) break;
      const Contour& c = contourOf(r);
      Point2 lateral = c.points[0];
      for (const Point2& q : c.points)
        if (side == Left ? q.y() > lateral.y() : q.y() < lateral.y()) lateral = q;
      edge.emplace_back(y, lateral);
    }
    if (edge.empty()) return armpitPoint(side);
    const std::size_t span = 3;
    for (std::size_t i = 0; i + span < edge.size(); ++i) {
      const float widening = std::abs(edge[i + span].second.y() - edge[i].second.y());
      const float fall = edge[i].first - edge[i + span].first;
      if (widening > 0 && fall / widening > std::tan(40.0f * 3.14159265f / 180) && std::abs(edge[i].second.y()) > 0.08f * height_)
        return horizontalToWorld(edge[i].second, edge[i].first);
    }
    return horizontalToWorld(edge.back().second, edge.back().first);
  }

  static constexpr float limbReach = 160;
  const SliceStack& stack_;
  const Segmentation& seg_;
  const SurfaceSections& surface_;
  float height_;
};

}  // namespace

PlaneGirth girthInPlane(const SurfaceSections& surface, const SectionPlane& plane, float reach) {
  const std::vector<Contour> contours = surface.section(plane, reach);
  const std::optional<std::size_t> c = containing(contours, Point2(0, 0));
  if (!c) return {};
  const Contour& contour = contours[*c];
  return {tapeLength(contour.points), perimeter(contour.points), contour.bridgedFraction(), true};
}

Result<Measurements> measureBody(const SliceStack& stack, const Segmentation& segmentation, const SurfaceSections& surface) {
  return Measurer(stack, segmentation, surface).run();
}

}  // namespace scanstation::body
