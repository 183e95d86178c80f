#include "scanstation/garment/dress_form.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <unordered_map>

namespace scanstation::garment {

namespace {

constexpr std::size_t partVotes = 16;  // points of a contour whose nearest faces name its part

// Heights of sections kept, at most: a body's grid has about a hundred, and the levels an edit
// moves (a dragged hem) come on top. Past this the cache starts again, rather than keep every
// height a long drag passed through.
constexpr std::size_t keptSections = 512;

}  // namespace

Result<BodyLevels> bodyLevels(const body::KeyLevels& k, const body::Measurements& m) {
  const body::Girth* waist = m.girth("waist");
  const body::Girth* chest = m.girth("chest");
  const body::Landmark* leftWrist = m.landmark("left_wrist");
  const body::Landmark* rightWrist = m.landmark("right_wrist");
  const body::Landmark* leftAnkle = m.landmark("left_ankle");
  const body::Landmark* rightAnkle = m.landmark("right_ankle");
  if (!waist || !chest || !leftWrist || !rightWrist || !leftAnkle || !rightAnkle)
    return fail(ErrorCode::InvalidInput, "the body lacks the waist, chest, wrists or ankles that garments are placed by");
  BodyLevels l;
  l.floor = k.floor;
  l.stature = k.crown - k.floor;
  l.crotch = k.crotch;
  l.waist = waist->point.y();
  l.chest = chest->point.y();
  l.armpits = k.armpit;
  l.armpit = std::min(k.armpit[body::Left], k.armpit[body::Right]);
  l.neck = k.neck;
  l.wrist = std::max(leftWrist->position.y(), rightWrist->position.y());
  l.ankle = std::max(leftAnkle->position.y(), rightAnkle->position.y());
  if (!(l.stature > 0 && l.floor < l.ankle && l.ankle < l.crotch && l.crotch < l.waist && l.waist < l.chest && l.chest < l.armpit &&
        l.armpit < l.neck && l.wrist < l.armpit))
    return fail(ErrorCode::InvalidInput, "the body's levels are out of order (floor, ankle, crotch, waist, chest, armpit, neck; wrist under the armpit)");
  return l;
}

struct DressForm::SectionCache {
  std::mutex mutex;
  std::unordered_map<float, std::vector<PartContour>> sections;
};

DressForm::DressForm(const body::BodySurface& surface, std::unique_ptr<body::SurfaceSections> sections, MeshDistanceQuery distance,
                     BodyLevels levels)
    : surface_(&surface), sections_(std::move(sections)), kept_(std::make_unique<SectionCache>()), distance_(std::move(distance)),
      levels_(levels) {}

DressForm::DressForm(DressForm&&) noexcept = default;
DressForm& DressForm::operator=(DressForm&&) noexcept = default;
DressForm::~DressForm() = default;

Result<DressForm> DressForm::create(const body::BodySurface& surface, const BodyLevels& levels) {
  if (surface.faceParts.size() != surface.mesh.triangles.size() || surface.vertexParts.size() != surface.mesh.vertices.size())
    return fail(ErrorCode::InvalidInput, "the body's surface lacks its parts");
  auto sections = body::meshSections(surface.mesh);
  if (!sections) return fail(sections.error());
  auto distance = MeshDistanceQuery::create(surface.mesh);
  if (!distance) return fail(distance.error());
  return DressForm(surface, std::move(*sections), std::move(*distance), levels);
}

std::vector<PartContour> DressForm::sectionAt(float y) const {
  {
    std::lock_guard lock(kept_->mutex);
    if (auto found = kept_->sections.find(y); found != kept_->sections.end()) return found->second;
  }
  std::vector<PartContour> out = cutAt(y);
  std::lock_guard lock(kept_->mutex);
  if (kept_->sections.size() >= keptSections) kept_->sections.clear();
  kept_->sections.emplace(y, out);
  return out;
}

std::vector<PartContour> DressForm::cutAt(float y) const {
  std::vector<PartContour> out;
  for (body::Contour& contour : sections_->section(body::SectionPlane::horizontal(y))) {
    std::array<std::size_t, body::bodyPartCount> votes{};
    for (std::size_t i = 0; i < partVotes; ++i) {
      const body::Point2& q = contour.points[i * contour.size() / partVotes];
      const ClosestPoint c = distance_.closest({q.y(), y, q.x()});
      if (c.triangle != ClosestPoint::kNoTriangle) ++votes[std::size_t(surface_->faceParts[c.triangle])];
    }
    const auto part = body::BodyPart(std::ranges::max_element(votes) - votes.begin());
    out.push_back({part, std::move(contour)});
  }
  return out;
}

}  // namespace scanstation::garment
