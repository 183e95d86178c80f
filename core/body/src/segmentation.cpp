#include "scanstation/body/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <optional>

namespace scanstation::body {

std::string_view partName(BodyPart part) {
  switch (part) {
    case BodyPart::Head: return "head";
    case BodyPart::Chest: return "chest";
    case BodyPart::Torso: return "torso";
    case BodyPart::LeftArm: return "left_arm";
    case BodyPart::RightArm: return "right_arm";
    case BodyPart::LeftLeg: return "left_leg";
    case BodyPart::RightLeg: return "right_leg";
  }
  return "unknown";
}

namespace {

constexpr float maxOffAxisMm = 200;

// Horizontal sections are in (u, v) = (z, x).
float worldX(const Point2& q) { return q.y(); }
Box2 worldXZ(const Box2& b) { return {{b.min.y(), b.min.x()}, {b.max.y(), b.max.x()}}; }

class Segmenter {
 public:
  Segmenter(const SliceStack& stack, const SurfaceSections& surface) : stack_(stack), surface_(surface) {}

  Result<Segmentation> run() {
    Segmentation s;
    s.floorY = surface_.floorHeight();
    s.parts.resize(stack_.slices.size());
    for (std::size_t k = 0; k < stack_.slices.size(); ++k) s.parts[k].assign(stack_.slices[k].contours.size(), BodyPart::Torso);
    const auto lowest = std::ranges::find_if(stack_.slices, [](const Slice& slice) { return !slice.contours.empty(); });
    if (lowest == stack_.slices.end()) return fail(ErrorCode::InvalidInput, "no surface found in any section: is the input empty?");
    if (lowest->y > s.floorY + 150)
      return fail(ErrorCode::InvalidInput,
                  fmt::format("the body does not reach the floor: its lowest point is {:.0f} mm above it; a standing "
                              "subject's feet are on the platform",
                              surface_.bounds().min.y() - s.floorY));
    const float top = surface_.bounds().max.y();
    const float height = top - s.floorY;
    if (height < 800 || height > 2300)
      return fail(ErrorCode::InvalidInput,
                  fmt::format("the body is {:.0f} mm tall: expected a standing person, 800 to 2300 mm", height));

    // Legs: the two biggest contours at ankle height, followed up until they meet.
    const std::size_t ankle = sliceAt(s.floorY + 0.06f * height);
    std::vector<std::uint32_t> order(stack_.slices[ankle].contours.size());
    std::iota(order.begin(), order.end(), 0u);
    std::ranges::sort(order, [&](std::uint32_t a, std::uint32_t b) { return area({std::uint32_t(ankle), a}) > area({std::uint32_t(ankle), b}); });
    if (order.size() < 2 || area({std::uint32_t(ankle), order[1]}) < 0.2f * area({std::uint32_t(ankle), order[0]}))
      return fail(ErrorCode::InvalidInput,
                  fmt::format("expected two legs at ankle height ({:.0f} mm), found {}: is this a person standing with the "
                              "feet apart?",
                              stack_.slices[ankle].y, order.size() < 2 ? order.size() : 1));
    std::array<std::vector<ContourRef>, 2> legPaths{followUp({std::uint32_t(ankle), order[0]}),
                                                     followUp({std::uint32_t(ankle), order[1]})};
    std::optional<std::size_t> merge;
    for (std::size_t i = 0; i < legPaths[0].size() && !merge; ++i)
      for (std::size_t j = 0; j < legPaths[1].size(); ++j)
        if (legPaths[0][i] == legPaths[1][j]) {
          merge = i;
          legPaths[1].resize(j);
          break;
        }
    const float crotchLow = s.floorY + 0.375f * height, crotchHigh = s.floorY + 0.5f * height;
    if (!merge) return fail(ErrorCode::InvalidInput, fmt::format("no crotch found between 0.375 H and 0.5 H ({:.0f} to {:.0f} mm): the legs never join; are the feet apart and is the whole body in view?", crotchLow, crotchHigh));
    const ContourRef crotchNode = legPaths[0][*merge];
    legPaths[0].resize(*merge);
    for (auto& path : legPaths) {  // and down from the ankles to the floor
      std::vector<ContourRef> below = followDown(path.front());
      path.insert(path.begin(), below.rbegin(), below.rend() - 1);
    }
    s.crotchY = stack_.slices[crotchNode.slice].y - 0.5f * stack_.spacing;
    if (s.crotchY < crotchLow || s.crotchY > crotchHigh)
      return fail(ErrorCode::InvalidInput, fmt::format("no crotch found between 0.375 H and 0.5 H ({:.0f} to {:.0f} mm): the legs join at {:.0f} mm; are the feet apart?", crotchLow, crotchHigh, s.crotchY));

    // The trunk: from the crotch up, always the biggest contour.
    s.trunk = followUp(crotchNode);
    const ContourRef crown = s.trunk.back();
    s.crownY = std::max(stack_.slices[crown.slice].y, surface_.topAbove(worldXZ(bounds(contourOf(crown).points))));
    if (stack_.openTop > s.crownY - stack_.spacing) s.crownY = std::max(s.crownY, stack_.openTop);  // the dome over dark hair
    const float stature = s.stature();
    std::vector<std::uint8_t> onTrunk = mark(s.trunk);
    std::vector<std::uint8_t> onLegs = mark(legPaths[0]);
    for (const ContourRef& r : legPaths[1]) onLegs[flat(r)] = 1;

    // Branches: what is left, grouped by the links between its contours.
    std::vector<std::uint32_t> group = branchGroups(onTrunk, onLegs);
    const float trunkX = worldX(areaCentroid(contourOf(crotchNode).points));
    // A scan is in the station's frame: the platform's axis is x = z = 0. A subject whose
    // footprint is centred far off it was partly outside the heads' views (and the volume the
    // cloud was cropped to).
    if (surface_.measured()) {
      const AxisAlignedBox box = surface_.bounds();
      const float offAxis = std::hypot(0.5f * (box.min.x() + box.max.x()), 0.5f * (box.min.z() + box.max.z()));
      if (offAxis > maxOffAxisMm)
        return fail(ErrorCode::InvalidInput,
                    fmt::format("the subject stands {:.0f} mm from the platform's centre (at most {:.0f}): step onto the "
                                "footprints in the middle and scan again",
                                offAxis, maxOffAxisMm));
    }
    struct Branch {
      float low = 1e9f, high = -1e9f, x = 0, weight = 0;
      bool joinsLeg = false;
      std::vector<ContourRef> members;
    };
    std::vector<Branch> branches(stack_.slices.size() ? flatCount() : 0);
    forEachContour([&](const ContourRef& r) {
      const std::size_t f = flat(r);
      if (onTrunk[f] || onLegs[f]) return;
      Branch& b = branches[group[f]];
      const float y = stack_.slices[r.slice].y;
      b.low = std::min(b.low, y);
      b.high = std::max(b.high, y);
      const float a = area(r);
      b.x += a * worldX(areaCentroid(contourOf(r).points));
      b.weight += a;
      b.members.push_back(r);
      for (std::uint32_t up : stack_.linkedAbove(r.slice, r.contour)) {
        b.joinsLeg |= onLegs[flat({r.slice + 1, up})] != 0;
      }
    });
    std::array<int, 2> armBranch{-1, -1};
    for (std::size_t g = 0; g < branches.size(); ++g) {
      Branch& b = branches[g];
      if (b.members.empty() || b.joinsLeg) continue;
      b.x = b.x / std::max(b.weight, 1e-6f) - trunkX;
      if (b.high - b.low < 0.12f * stature || std::abs(b.x) < 0.08f * stature) continue;
      const Side side = b.x > 0 ? Left : Right;
      if (armBranch[side] < 0 || b.high - b.low > branches[std::size_t(armBranch[side])].high - branches[std::size_t(armBranch[side])].low)
        armBranch[side] = int(g);
    }
    const float armpitLow = s.floorY + 0.6f * stature, armpitHigh = s.floorY + 0.85f * stature;
    for (Side side : {Left, Right}) {
      const char* name = side == Left ? "left" : "right";
      if (armBranch[side] < 0)
        return fail(ErrorCode::InvalidInput, fmt::format("no {} arm found apart from the torso: are the arms held away from the body, as the pose picture shows?", name));
      const Branch& b = branches[std::size_t(armBranch[side])];
      s.armpitY[side] = b.high + 0.5f * stack_.spacing;
      if (s.armpitY[side] < armpitLow || s.armpitY[side] > armpitHigh)
        return fail(ErrorCode::InvalidInput, fmt::format("the {} arm joins the torso at {:.0f} mm, expected an armpit between 0.6 H and 0.85 H ({:.0f} to {:.0f} mm): are the arms held away from the body?", name, s.armpitY[side], armpitLow, armpitHigh));
      s.arms[side] = armChain(b.members);
      for (const ContourRef& r : b.members) s.parts[r.slice][r.contour] = side == Left ? BodyPart::LeftArm : BodyPart::RightArm;
    }
    s.chestY = std::max(s.armpitY[Left], s.armpitY[Right]);

    // Neck: the narrowest trunk section in 6.7/8 H .. 7.2/8 H.
    float narrowest = 1e9f;
    for (const ContourRef& r : s.trunk) {
      const float y = stack_.slices[r.slice].y - s.floorY;
      if (y < 6.7f / 8 * stature || y > 7.2f / 8 * stature) continue;
      const float girth = tapeLength(contourOf(r).points);
      if (girth < narrowest) {
        narrowest = girth;
        s.neckY = stack_.slices[r.slice].y;
      }
    }
    if (narrowest == 1e9f) return fail(ErrorCode::InvalidInput, "no neck found between 6.7/8 H and 7.2/8 H: is the head in view?");

    for (const ContourRef& r : s.trunk) {
      const float y = stack_.slices[r.slice].y;
      s.parts[r.slice][r.contour] = y >= s.neckY ? BodyPart::Head : y >= s.chestY ? BodyPart::Chest : BodyPart::Torso;
    }
    for (Side side : {Left, Right}) {
      // The paths were started from the two biggest ankle contours in either order.
      const Side pathSide = worldX(areaCentroid(contourOf(legPaths[0].front()).points)) > trunkX ? side : Side(1 - side);
      s.legs[side] = legPaths[pathSide];
      for (const ContourRef& r : s.legs[side]) s.parts[r.slice][r.contour] = side == Left ? BodyPart::LeftLeg : BodyPart::RightLeg;
    }
    // Everything else (toes, fingers, ears, scraps) takes the part of what it joins, or of the
    // part nearest below the crotch for scraps under it.
    for (std::size_t g = 0; g < branches.size(); ++g) {
      const Branch& b = branches[g];
      if (b.members.empty() || int(g) == armBranch[Left] || int(g) == armBranch[Right]) continue;
      for (const ContourRef& r : b.members) s.parts[r.slice][r.contour] = partNear(s, r, trunkX);
    }
    return s;
  }

 private:
  const Contour& contourOf(const ContourRef& r) const { return stack_.slices[r.slice].contours[r.contour]; }
  float area(const ContourRef& r) const { return signedArea(contourOf(r).points); }

  std::size_t sliceAt(float y) const {
    std::size_t best = 0;
    for (std::size_t k = 0; k < stack_.slices.size(); ++k)
      if (std::abs(stack_.slices[k].y - y) < std::abs(stack_.slices[best].y - y)) best = k;
    return best;
  }

  std::vector<ContourRef> followUp(ContourRef at) const {
    std::vector<ContourRef> path{at};
    while (true) {
      const auto above = stack_.linkedAbove(at.slice, at.contour);
      if (above.empty()) return path;
      std::uint32_t best = above[0];
      for (std::uint32_t c : above)
        if (area({at.slice + 1, c}) > area({at.slice + 1, best})) best = c;
      at = {at.slice + 1, best};
      path.push_back(at);
    }
  }

  std::vector<ContourRef> followDown(ContourRef at) const {
    std::vector<ContourRef> path{at};
    while (true) {
      const auto below = stack_.linkedBelow(at.slice, at.contour);
      if (below.empty()) return path;
      std::uint32_t best = below[0];
      for (std::uint32_t c : below)
        if (area({at.slice - 1, c}) > area({at.slice - 1, best})) best = c;
      at = {at.slice - 1, best};
      path.push_back(at);
    }
  }

  void buildOffsets() const {
    if (!offsets_.empty()) return;
    offsets_.resize(stack_.slices.size() + 1, 0);
    for (std::size_t k = 0; k < stack_.slices.size(); ++k) offsets_[k + 1] = offsets_[k] + stack_.slices[k].contours.size();
  }
  std::size_t flat(const ContourRef& r) const {
    buildOffsets();
    return offsets_[r.slice] + r.contour;
  }
  std::size_t flatCount() const {
    buildOffsets();
    return offsets_.back();
  }
  template <typename Fn>
  void forEachContour(Fn&& fn) const {
    for (std::uint32_t k = 0; k < stack_.slices.size(); ++k)
      for (std::uint32_t c = 0; c < stack_.slices[k].contours.size(); ++c) fn(ContourRef{k, c});
  }
  std::vector<std::uint8_t> mark(const std::vector<ContourRef>& refs) const {
    std::vector<std::uint8_t> marked(flatCount(), 0);
    for (const ContourRef& r : refs) marked[flat(r)] = 1;
    return marked;
  }

  // Union-find over the contours on neither trunk nor legs, joined along the stack's links.
  std::vector<std::uint32_t> branchGroups(const std::vector<std::uint8_t>& onTrunk, const std::vector<std::uint8_t>& onLegs) const {
    std::vector<std::uint32_t> parent(flatCount());
    std::iota(parent.begin(), parent.end(), 0u);
    auto root = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (std::uint32_t k = 0; k < stack_.links.size(); ++k)
      for (const SliceLink& link : stack_.links[k]) {
        const std::size_t a = flat({k, link.lower}), b = flat({k + 1, link.upper});
        if (onTrunk[a] || onLegs[a] || onTrunk[b] || onLegs[b]) continue;
        parent[root(std::uint32_t(a))] = root(std::uint32_t(b));
      }
    for (std::uint32_t x = 0; x < parent.size(); ++x) parent[x] = root(x);
    return parent;
  }

  // The arm's main chain: per slice its biggest contour (the hand's fingers are side branches).
  std::vector<ContourRef> armChain(std::vector<ContourRef> members) const {
    std::ranges::sort(members, [&](const ContourRef& a, const ContourRef& b) {
      return a.slice != b.slice ? a.slice < b.slice : area(a) > area(b);
    });
    std::vector<ContourRef> chain;
    for (const ContourRef& r : members)
      if (chain.empty() || chain.back().slice != r.slice) chain.push_back(r);
    return chain;
  }

  BodyPart partNear(const Segmentation& s, const ContourRef& r, float trunkX) const {
    const float y = stack_.slices[r.slice].y;
    const bool left = worldX(areaCentroid(contourOf(r).points)) > trunkX;
    if (y < s.crotchY) return left ? BodyPart::LeftLeg : BodyPart::RightLeg;
    return y >= s.neckY ? BodyPart::Head : y >= s.chestY ? BodyPart::Chest : BodyPart::Torso;
  }

  const SliceStack& stack_;
  const SurfaceSections& surface_;
  mutable std::vector<std::size_t> offsets_;
};

}  // namespace

Result<Segmentation> segmentBody(const SliceStack& stack, const SurfaceSections& surface) {
  return Segmenter(stack, surface).run();
}

}  // namespace scanstation::body
