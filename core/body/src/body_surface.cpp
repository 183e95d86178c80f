#include "scanstation/body/body_surface.hpp"

#include <algorithm>
#include <limits>

#include "scanstation/body/ring_weave.hpp"
#include "scanstation/common/parallel.hpp"

namespace scanstation::body {
namespace {

constexpr std::uint32_t noRing = std::numeric_limits<std::uint32_t>::max();

// Notches narrower than `width` and at most `depth` deep -- between toes, the slit of the lips --
// are bridged at their mouth: between contours a few mm apart no tiling can follow a notch that
// opens or closes, and sampling its two sides can cross them. The model keeps the body's shape
// at its sampling.
Contour withoutNotches(const Contour& contour, float width = 4.0f, float depth = 60.0f) {
  const std::vector<Point2>& p = contour.points;
  const std::size_t n = p.size();
  std::vector<std::uint8_t> dropped(n, 0);
  for (std::size_t a = 0; a < n; ++a) {
    if (dropped[a]) continue;
    float path = 0;
    std::size_t mouth = a;
    for (std::size_t step = 1; step < n / 2 && path < 2 * depth; ++step) {
      const std::size_t b = (a + step) % n;
      path += (p[b] - p[(b + n - 1) % n]).norm();
      if (path >= 3 * width && (p[b] - p[a]).norm() < width) mouth = b;  // the farthest such b
    }
    for (std::size_t k = (a + 1) % n; mouth != a && k != mouth; k = (k + 1) % n) dropped[k] = 1;
  }
  Contour kept;
  for (std::size_t k = 0; k < n; ++k)
    if (!dropped[k]) {
      kept.points.push_back(p[k]);
      kept.bridged.push_back(contour.bridged[k]);
    }
  return kept.size() >= 3 ? kept : contour;
}

class SurfaceBuilder {
 public:
  SurfaceBuilder(const SliceStack& stack, const Segmentation& seg, const LevelOfDetail& lod, unsigned threads)
      : stack_(stack), seg_(seg), lod_(lod), threads_(threads) {}

  Result<BodySurface> run() {
    splitX_ = {lateralEdge(Left), lateralEdge(Right)};
    markBody();
    const RingStack rings = sampledRings();
    WovenRings woven = weaveRings(rings, RingEnds::Capped, threads_);
    surface_.mesh = std::move(woven.mesh);
    for (const RingPoint& o : woven.origins)
      surface_.vertexParts.push_back(vertexPart(seg_.parts[o.level][contourOf_[o.level][o.ring]], rings.levels[o.level].rings[o.ring][o.point]));
    for (const auto& t : surface_.mesh.triangles) {
      const BodyPart a = surface_.vertexParts[t[0]], b = surface_.vertexParts[t[1]], c = surface_.vertexParts[t[2]];
      surface_.faceParts.push_back(b == c ? b : a);
    }
    if (surface_.mesh.triangles.empty()) return fail(ErrorCode::InvalidInput, "no surface could be woven from the sections");
    return std::move(surface_);
  }

 private:
  // The woven contours, sampled (per slice, on all cores), as one ring stack; contourOf_ keeps
  // which contour each ring is.
  RingStack sampledRings() {
    const std::size_t slices = stack_.slices.size();
    RingStack rings;
    rings.levels.resize(slices);
    std::vector<std::vector<std::uint32_t>> ringOf(slices);  // per slice, per contour: its ring, or none
    contourOf_.assign(slices, {});
    for (std::size_t k = 0; k < slices; ++k) {
      rings.levels[k].y = stack_.slices[k].y;
      ringOf[k].assign(stack_.slices[k].contours.size(), noRing);
      for (std::uint32_t c = 0; c < stack_.slices[k].contours.size(); ++c)
        if (woven(k, c)) {
          ringOf[k][c] = std::uint32_t(contourOf_[k].size());
          contourOf_[k].push_back(c);
        }
      rings.levels[k].rings.resize(contourOf_[k].size());
    }
    (void)parallelFor(slices, threads_, [&](std::size_t k) -> Status {
      for (std::uint32_t r = 0; r < contourOf_[k].size(); ++r) rings.levels[k].rings[r] = sampleRing(k, contourOf_[k][r]);
      return {};
    });
    rings.links.resize(stack_.links.size());
    for (std::size_t k = 0; k < stack_.links.size(); ++k)
      for (const SliceLink& link : stack_.links[k])
        if (ringOf[k][link.lower] != noRing && ringOf[k + 1][link.upper] != noRing)
          rings.links[k].push_back({ringOf[k][link.lower], ringOf[k + 1][link.upper]});
    return rings;
  }

  // The body is what the trunk's sections are linked to, transitively. Pieces of a scan linked to
  // none of it (a fingertip seen apart from its hand) are not woven: the body is one surface.
  void markBody() {
    inBody_.resize(stack_.slices.size());
    for (std::size_t k = 0; k < stack_.slices.size(); ++k) inBody_[k].assign(stack_.slices[k].contours.size(), 0);
    std::vector<ContourRef> todo = seg_.trunk;
    while (!todo.empty()) {
      const ContourRef r = todo.back();
      todo.pop_back();
      if (inBody_[r.slice][r.contour]) continue;
      inBody_[r.slice][r.contour] = 1;
      for (std::uint32_t up : stack_.linkedAbove(r.slice, r.contour)) todo.push_back({std::uint32_t(r.slice + 1), up});
      for (std::uint32_t down : stack_.linkedBelow(r.slice, r.contour)) todo.push_back({std::uint32_t(r.slice - 1), down});
    }
  }

  // A contour is woven when it is part of the body and linked to a neighbouring section.
  bool woven(std::size_t k, std::uint32_t c) const {
    return inBody_[k][c] && (!stack_.linkedAbove(k, c).empty() || !stack_.linkedBelow(k, c).empty());
  }

  // The torso's side at the armpit: the lateral extreme of the trunk's section just below it.
  float lateralEdge(Side side) const {
    float best = 0;
    float bestY = -1e9f;
    for (const ContourRef& r : seg_.trunk) {
      const float y = stack_.slices[r.slice].y;
      if (y >= seg_.armpitY[side] || y <= bestY) continue;
      bestY = y;
      const auto& points = stack_.slices[r.slice].contours[r.contour].points;
      best = points[0].y();
      for (const Point2& q : points) best = side == Left ? std::max(best, q.y()) : std::min(best, q.y());
    }
    return best;
  }

  BodyPart vertexPart(BodyPart contourPart, const Point2& q) const {
    if (contourPart != BodyPart::Chest) return contourPart;
    if (q.y() > splitX_[Left]) return BodyPart::LeftArm;
    if (q.y() < splitX_[Right]) return BodyPart::RightArm;
    return contourPart;
  }

  // The ring's kept points.
  std::vector<Point2> sampleRing(std::size_t k, std::uint32_t c) const {
    const Contour contour = withoutNotches(stack_.slices[k].contours[c]);
    const BodyPart part = seg_.parts[k][c];
    // Shoulder sections: split where the armpits' vertical lines cross them (three centroids).
    std::vector<std::uint32_t> splits;
    if (part == BodyPart::Chest) {
      for (std::uint32_t i = 0; i < contour.size(); ++i) {
        const BodyPart a = vertexPart(part, contour.points[i]), b = vertexPart(part, contour.points[(i + 1) % contour.size()]);
        if (a != b) splits.push_back(i);
      }
    }
    std::vector<Point2> ring;
    for (std::uint32_t i : sampleContour(contour, lod_[part], lod_.maxDeviationMm, splits)) ring.push_back(contour.points[i]);
    return ring;
  }



  const SliceStack& stack_;
  const Segmentation& seg_;
  const LevelOfDetail& lod_;
  unsigned threads_;
  std::array<float, 2> splitX_{};
  std::vector<std::vector<std::uint8_t>> inBody_;     // per slice, per contour
  std::vector<std::vector<std::uint32_t>> contourOf_;  // per level, per ring: its contour
  BodySurface surface_;
};

}  // namespace

Result<BodySurface> buildBodySurface(const SliceStack& stack, const Segmentation& segmentation, const LevelOfDetail& lod,
                                     unsigned threads) {
  if (Status valid = lod.validate(); !valid) return fail(valid.error());
  return SurfaceBuilder(stack, segmentation, lod, threads).run();
}

}  // namespace scanstation::body
