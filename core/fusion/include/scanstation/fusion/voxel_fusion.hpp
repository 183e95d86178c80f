#pragma once
// Fusing the heads' cleaned points: where several points (of one head or of several) fall in
// the same voxel and face the same way, they are one surface sample, and become one point,
// their weighted mean (weights: confidence x view cosine). The fused cloud so has an even
// density and less noise than any head alone. Points in one voxel that face apart (the two
// sides of a finger) stay apart.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "scanstation/fusion/clean_head.hpp"
#include "scanstation/mesh/point_cloud.hpp"

namespace scanstation {

struct FusionOptions {
  float voxelMm = 2;
  float normalMergeCosine = 0.5f;  // points whose normals are closer than 60 deg merge
  unsigned threads = 0;            // 0: one per core
};

// Fuses scan after scan, keeping its hash tables between scans (fresh memory costs more
// than the fusing itself). Not thread-safe: one scan at a time.
class VoxelFusion {
 public:
  explicit VoxelFusion(FusionOptions options = {});
  VoxelFusion(VoxelFusion&&) noexcept;
  VoxelFusion& operator=(VoxelFusion&&) noexcept;
  ~VoxelFusion();

  // Sizes (and touches) the tables for scans of about this many surfels.
  void prepare(std::size_t surfels);
  // The heads' surfels, one span per head.
  PointCloud fuse(std::span<const std::span<const Surfel>> heads, std::vector<std::string> headIds);

 private:
  struct State;
  FusionOptions options_;
  std::unique_ptr<State> state_;
};

// One-off fusion of one set of surfels.
PointCloud fuseSurfels(std::span<const Surfel> surfels, std::vector<std::string> headIds, const FusionOptions& options = {});

}  // namespace scanstation
