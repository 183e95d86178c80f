#include "scanstation/fusion/voxel_fusion.hpp"

#include <bit>
#include <cmath>

#include "scanstation/common/parallel.hpp"

namespace scanstation {
namespace {

struct Accumulator {
  Eigen::Vector3f weightedPosition = Eigen::Vector3f::Zero();
  Eigen::Vector3f weightedNormal = Eigen::Vector3f::Zero();
  float weight = 0;
  float weightedConfidence = 0;
  float bestWeight = 0;
  std::uint8_t bestHead = 0;
  std::int32_t next = -1;  // the next accumulator of the same voxel
  std::uint64_t key = 0;

  Eigen::Vector3f mean() const { return weightedPosition / weight; }
  void absorb(const Accumulator& other) {
    weightedPosition += other.weightedPosition;
    weightedNormal += other.weightedNormal;
    weight += other.weight;
    weightedConfidence += other.weightedConfidence;
    if (other.bestWeight > bestWeight) {
      bestWeight = other.bestWeight;
      bestHead = other.bestHead;
    }
  }
};

// An open-addressing hash table from voxel key to its first accumulator: the fused scan's
// million voxels are inserted in one pass, with no allocation per voxel.
class VoxelTable {
 public:
  // Empties the table for about `expected` keys, keeping its memory when it is big enough.
  void reset(std::size_t expected) {
    const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * expected));
    if (capacity > keys_.size()) {
      keys_.assign(capacity, 0);
      heads_.assign(capacity, -1);
    } else {
      std::fill(keys_.begin(), keys_.end(), 0);
      std::fill(heads_.begin(), heads_.end(), -1);
    }
    shift_ = 64 - std::countr_zero(keys_.size());
  }
  // The slot of `key` (key != 0), inserting it when new.
  std::int32_t& firstAccumulator(std::uint64_t key) {
    std::size_t slot = slotOf(key);
    while (keys_[slot] != key) {
      if (keys_[slot] == 0) {
        keys_[slot] = key;
        break;
      }
      slot = (slot + 1) & (keys_.size() - 1);
    }
    return heads_[slot];
  }
  // The first accumulator of `key`, -1 when the voxel is empty.
  std::int32_t find(std::uint64_t key) const {
    for (std::size_t slot = slotOf(key); keys_[slot] != 0; slot = (slot + 1) & (keys_.size() - 1))
      if (keys_[slot] == key) return heads_[slot];
    return -1;
  }

 private:
  std::size_t slotOf(std::uint64_t key) const { return std::size_t((key * 0x9e3779b97f4a7c15ull) >> shift_); }
  int shift_ = 0;
  std::vector<std::uint64_t> keys_;
  std::vector<std::int32_t> heads_;
};

// 21 bits per axis (x highest), offset so that every coordinate of the booth is positive;
// +1 keeps 0 free for the table's empty slots.
constexpr int kAxisShift[3] = {42, 21, 0};

std::uint64_t voxelKey(const Eigen::Vector3f& p, float inverseVoxel) {
  constexpr std::int64_t kOffset = 1 << 20;
  auto axis = [&](float v) { return std::uint64_t(std::int64_t(std::floor(v * inverseVoxel)) + kOffset) & 0x1fffff; };
  return ((axis(p.x()) << kAxisShift[0]) | (axis(p.y()) << kAxisShift[1]) | axis(p.z())) + 1;
}

std::size_t partOf(std::uint64_t key, std::size_t parts) { return std::size_t((key * 0x9e3779b97f4a7c15ull) >> 32) % parts; }

struct Part {
  VoxelTable table;
  std::vector<Accumulator> accumulators;
};

// Accumulates the surfels whose voxel falls in `part` of `parts` (by key) into `out`: parts
// share no voxel, so they run on separate threads with no locking.
void accumulatePart(std::span<const std::span<const Surfel>> heads, std::size_t surfelCount, std::size_t part,
                    std::size_t parts, float inverseVoxel, float mergeCosine, Part& out) {
  out.table.reset(surfelCount / (2 * parts));
  out.accumulators.clear();
  std::uint64_t lastKey = 0;
  std::int32_t* lastLink = nullptr;
  for (const auto& surfels : heads) {
    for (const Surfel& s : surfels) {
      const std::uint64_t key = voxelKey(s.position, inverseVoxel);
      if (partOf(key, parts) != part) continue;
      // Surfels come in scan-line order, so neighbours often share a voxel: skip the lookup.
      std::int32_t* link = key == lastKey ? lastLink : &out.table.firstAccumulator(key);
      lastKey = key;
      lastLink = link;
      while (*link >= 0) {
        Accumulator& a = out.accumulators[std::size_t(*link)];
        if (a.weightedNormal.dot(s.normal) >= mergeCosine * a.weightedNormal.norm()) break;
        link = &a.next;
      }
      std::int32_t index = *link;
      if (index < 0) {
        index = std::int32_t(out.accumulators.size());
        *link = index;  // before emplace_back: `link` may point into `accumulators`
        out.accumulators.emplace_back().key = key;
      }
      Accumulator single;
      single.weightedPosition = s.weight * s.position;
      single.weightedNormal = s.weight * s.normal;
      single.weight = s.weight;
      single.weightedConfidence = s.weight * s.confidence;
      single.bestWeight = s.weight;
      single.bestHead = s.head;
      out.accumulators[std::size_t(index)].absorb(single);
    }
  }
}

// Noise scatters one surface's points across the voxel boundary it lies near, splitting
// them into two accumulators whose means are each biased to their side. Each accumulator
// is joined with the one in the next voxel along its normal's main axis when both face
// alike and lie within a voxel of each other, restoring the unbiased mean.
class BoundaryMerger {
 public:
  BoundaryMerger(std::vector<Part>& parts, float voxel, float mergeCosine, std::vector<std::size_t>& parent)
      : parts_(parts), voxel_(voxel), cosine_(mergeCosine), parent_(parent) {
    parent_.clear();
    for (const Part& p : parts_) {
      offsets_.push_back(parent_.size());
      for (std::size_t i = 0; i < p.accumulators.size(); ++i) parent_.push_back(parent_.size());
    }
  }

  void run() {
    for (std::size_t p = 0; p < parts_.size(); ++p)
      for (std::size_t i = 0; i < parts_[p].accumulators.size(); ++i) joinAlongNormal(p, i);
  }

  // Adds every member's sums to its set's root; the roots are then the fused points.
  void gatherIntoRoots() {
    for (std::size_t p = 0; p < parts_.size(); ++p)
      for (std::size_t i = 0; i < parts_[p].accumulators.size(); ++i) {
        const std::size_t root = find(offsets_[p] + i);
        if (root != offsets_[p] + i) {
          accumulatorAt(root).absorb(parts_[p].accumulators[i]);
          parts_[p].accumulators[i].weight = 0;  // now counted in its root
        }
      }
  }

 private:
  void joinAlongNormal(std::size_t p, std::size_t i) {
    const Accumulator& a = parts_[p].accumulators[i];
    const Eigen::Vector3f n = a.weightedNormal.normalized();
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const std::uint64_t neighbourKey = a.key + (std::uint64_t(1) << kAxisShift[axis]);
    const std::size_t q = partOf(neighbourKey, parts_.size());
    const Eigen::Vector3f mean = a.mean();
    for (std::int32_t j = parts_[q].table.find(neighbourKey); j >= 0; j = parts_[q].accumulators[std::size_t(j)].next) {
      const Accumulator& b = parts_[q].accumulators[std::size_t(j)];
      if (b.weightedNormal.dot(n) >= cosine_ * b.weightedNormal.norm() && (b.mean() - mean).squaredNorm() < voxel_ * voxel_) {
        unite(offsets_[p] + i, offsets_[q] + std::size_t(j));
        return;
      }
    }
  }

  Accumulator& accumulatorAt(std::size_t global) {
    const std::size_t p = std::size_t(std::ranges::upper_bound(offsets_, global) - offsets_.begin()) - 1;
    return parts_[p].accumulators[global - offsets_[p]];
  }

  std::size_t find(std::size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

  std::vector<Part>& parts_;
  float voxel_;
  float cosine_;
  std::vector<std::size_t> offsets_;
  std::vector<std::size_t>& parent_;
};

}  // namespace

struct VoxelFusion::State {
  std::vector<Part> parts;
  std::vector<std::size_t> parent;
};

VoxelFusion::VoxelFusion(FusionOptions options) : options_(options), state_(std::make_unique<State>()) {
  state_->parts.resize(options_.threads != 0 ? options_.threads : defaultThreadCount());
}
VoxelFusion::VoxelFusion(VoxelFusion&&) noexcept = default;
VoxelFusion& VoxelFusion::operator=(VoxelFusion&&) noexcept = default;
VoxelFusion::~VoxelFusion() = default;

void VoxelFusion::prepare(std::size_t surfels) {
  for (Part& part : state_->parts) {
    part.table.reset(surfels / (2 * state_->parts.size()));
    part.accumulators.resize(surfels / (3 * state_->parts.size()));
    part.accumulators.clear();
  }
  state_->parent.resize(surfels / 3);
  state_->parent.clear();
}

PointCloud VoxelFusion::fuse(std::span<const std::span<const Surfel>> heads, std::vector<std::string> headIds) {
  std::vector<Part>& parts = state_->parts;
  std::size_t surfelCount = 0;
  for (const auto& h : heads) surfelCount += h.size();
  (void)parallelFor(parts.size(), unsigned(parts.size()), [&](std::size_t part) -> Status {
    accumulatePart(heads, surfelCount, part, parts.size(), 1.f / options_.voxelMm, options_.normalMergeCosine, parts[part]);
    return {};
  });
  BoundaryMerger merger(parts, options_.voxelMm, options_.normalMergeCosine, state_->parent);
  merger.run();
  merger.gatherIntoRoots();

  PointCloud cloud;
  cloud.heads = std::move(headIds);
  cloud.points.reserve(state_->parent.size());
  for (const Part& part : parts) {
    for (const Accumulator& a : part.accumulators) {
      if (!(a.weight > 0)) continue;
      cloud.points.push_back({a.mean(), a.weightedNormal.normalized(), a.weightedConfidence / a.weight, a.bestHead});
    }
  }
  return cloud;
}

PointCloud fuseSurfels(std::span<const Surfel> surfels, std::vector<std::string> headIds, const FusionOptions& options) {
  const std::span<const Surfel> heads[] = {surfels};
  return VoxelFusion(options).fuse(heads, std::move(headIds));
}

}  // namespace scanstation
