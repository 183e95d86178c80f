#pragma once
// Binary glTF 2.0 (.glb) of a triangle mesh, for browsers (three.js) and exchange. One mesh
// node; the triangles in groups, each group a primitive with its own material (a body's
// parts each in their colour). Positions are converted from the project's millimetres to
// glTF's metres; the axes already agree (+Y up, the subject facing +Z).
//
// Layout: 12-byte header, a JSON chunk padded with spaces and a BIN chunk padded with zeros to
// 4 bytes; POSITION and NORMAL share the vertices, each primitive has its own index list
// (unsigned int). The POSITION accessor has min and max, as the specification requires.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

struct GlbMaterial {
  std::string name;
  std::array<float, 4> baseColor{0.8f, 0.8f, 0.8f, 1.0f};  // linear RGBA, 0..1
};

struct GlbScene {
  std::string name;  // of the mesh and its node
  const TriangleMesh* mesh = nullptr;
  std::vector<std::uint32_t> triangleMaterials;  // per triangle, an index into materials
  std::vector<GlbMaterial> materials;
};

// The .glb file's bytes. Fails on an empty or invalid mesh, or a material index out of range.
Result<std::string> meshToGlb(const GlbScene& scene);

}  // namespace scanstation
