#include "scene_parts.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace scanstation::scene {
namespace {

std::string withoutBlanks(std::string name) {
  std::ranges::replace_if(name, [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }, '_');
  return name.empty() ? "unnamed" : name;
}

// Hands out each name once: a repeat gets "_2", "_3", ... (itself checked against those taken).
class NameTable {
 public:
  std::string take(const std::string& wanted) {
    std::string name = withoutBlanks(wanted);
    for (int n = 2; taken_.contains(name); ++n) name = withoutBlanks(wanted) + "_" + std::to_string(n);
    taken_[name] = true;
    return name;
  }

 private:
  std::map<std::string, bool> taken_;
};

}  // namespace

Status check(const Scene& scene) {
  if (scene.meshes.empty()) return fail(ErrorCode::InvalidInput, "the scene has no meshes");
  for (const SceneMesh& m : scene.meshes) {
    const std::string what = "mesh '" + m.name + "'";
    if (m.mesh == nullptr || m.mesh->empty()) return fail(ErrorCode::InvalidInput, what + " has no triangles");
    if (auto ok = m.mesh->validate(); !ok) return fail(ok.error().context(what));
    if (m.materials.empty()) return fail(ErrorCode::InvalidInput, what + " has no material");
    if (!m.triangleMaterials.empty() && m.triangleMaterials.size() != m.mesh->triangles.size())
      return fail(ErrorCode::InvalidInput, what + ": " + std::to_string(m.triangleMaterials.size()) + " material indices for " +
                                               std::to_string(m.mesh->triangles.size()) + " triangles");
    for (std::size_t t = 0; t < m.triangleMaterials.size(); ++t)
      if (m.triangleMaterials[t] >= m.materials.size())
        return fail(ErrorCode::InvalidInput, what + ": triangle " + std::to_string(t) + " has material " +
                                                 std::to_string(m.triangleMaterials[t]) + " of " + std::to_string(m.materials.size()));
  }
  return {};
}

Names distinctNames(const Scene& scene) {
  Names names;
  NameTable meshNames, materialNames;
  for (const SceneMesh& m : scene.meshes) {
    names.meshes.push_back(meshNames.take(m.name));
    auto& materials = names.materials.emplace_back();
    for (const SceneMaterial& material : m.materials) materials.push_back(materialNames.take(material.name));
  }
  return names;
}

float srgb(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

std::uint8_t srgbByte(float linear) { return std::uint8_t(std::lround(srgb(linear) * 255.0f)); }

}  // namespace scanstation::scene
