#pragma once
// What the three scene writers share, private to this module: the checks of a scene, its
// distinct names, metres and sRGB.

#include <cstdint>
#include <string>
#include <vector>

#include "scanstation/io/scene_export.hpp"

namespace scanstation::scene {

constexpr float kMetresPerMillimetre = 0.001f;

// Every mesh non-empty and valid, with materials, and every triangle's material in range.
Status check(const Scene& scene);

// The names the writers use: distinct across the scene (meshes among meshes, materials among
// all the scene's materials), blanks replaced.
struct Names {
  std::vector<std::string> meshes;                  // per mesh
  std::vector<std::vector<std::string>> materials;  // per mesh, per material
};
Names distinctNames(const Scene& scene);

// The material of triangle t of `mesh` (the first when the mesh gives none per triangle).
inline std::uint32_t materialOf(const SceneMesh& mesh, std::size_t t) {
  return mesh.triangleMaterials.empty() ? 0 : mesh.triangleMaterials[t];
}

// A linear colour channel (0..1) as an 8-bit sRGB value, as OBJ viewers and PLY readers show colours.
std::uint8_t srgbByte(float linear);
float srgb(float linear);

}  // namespace scanstation::scene
