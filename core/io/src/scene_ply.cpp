// The whole scene as one binary PLY in metres (like the glb), every face coloured by its
// material: per-face colour, because a triangle has one material and a vertex on the border
// of two body parts has no one colour.
#include <fmt/format.h>

#include <cstring>

#include "scanstation/io/scene_export.hpp"
#include "scene_parts.hpp"

namespace scanstation {
namespace {

template <typename T>
void appendBinary(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // little-endian, as the header says and every machine this runs on is
  out.append(bytes, sizeof(T));
}

std::string plyHeader(const Scene& scene, const scene::Names& names) {
  std::size_t vertices = 0, faces = 0;
  std::string meshes;
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    const TriangleMesh& mesh = *scene.meshes[i].mesh;
    meshes += fmt::format("comment mesh {} vertices {} {} faces {} {}\n", names.meshes[i], vertices, mesh.vertices.size(), faces,
                          mesh.triangles.size());
    vertices += mesh.vertices.size();
    faces += mesh.triangles.size();
  }
  return fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment scanstation-scene version 1, metres, +Y up\n{}"
      "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n"
      "element face {}\nproperty list uchar uint vertex_indices\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n",
      meshes, vertices, faces);
}

}  // namespace

Result<std::string> sceneToPly(const Scene& scene) {
  if (auto ok = scene::check(scene); !ok) return fail(ok.error().context("ply"));
  std::string out = plyHeader(scene, scene::distinctNames(scene));
  for (const SceneMesh& m : scene.meshes)
    for (const Eigen::Vector3f& v : m.mesh->vertices)
      for (int axis = 0; axis < 3; ++axis) appendBinary(out, v[axis] * scene::kMetresPerMillimetre);
  std::uint32_t first = 0;
  for (const SceneMesh& m : scene.meshes) {
    for (std::size_t t = 0; t < m.mesh->triangles.size(); ++t) {
      appendBinary(out, std::uint8_t{3});
      for (const std::uint32_t index : m.mesh->triangles[t]) appendBinary(out, first + index);
      const auto& colour = m.materials[scene::materialOf(m, t)].baseColor;
      for (int channel = 0; channel < 3; ++channel) appendBinary(out, scene::srgbByte(colour[channel]));
    }
    first += std::uint32_t(m.mesh->vertices.size());
  }
  return out;
}

}  // namespace scanstation
