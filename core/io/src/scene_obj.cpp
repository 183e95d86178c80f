// The scene as OBJ + MTL, in metres like the glb (so that a tool that imports both sees the
// same sizes). Indices are global across the file, as OBJ requires: each object's `v` and `vn`
// lines come before its faces, which refer to them as `v//vn`.
#include <fmt/format.h>

#include "scanstation/common/files.hpp"
#include "scanstation/io/scene_export.hpp"
#include "scene_parts.hpp"
#include "text_tokens.hpp"

namespace scanstation {
namespace {

void appendTriple(std::string& out, const char* statement, const Eigen::Vector3f& v) {
  out += statement;
  for (int axis = 0; axis < 3; ++axis) {
    out += ' ';
    text::appendNumber(out, v[axis]);
  }
  out += '\n';
}

// One object: its vertices and normals, then its faces grouped by material. `first` is the
// 1-based number of its first vertex in the file.
void appendObject(std::string& out, const SceneMesh& sceneMesh, const std::string& name, const std::vector<std::string>& materialNames,
                  std::uint64_t first) {
  const TriangleMesh& mesh = *sceneMesh.mesh;
  out += "o " + name + "\ng " + name + "\n";
  for (const Eigen::Vector3f& v : mesh.vertices) appendTriple(out, "v", v * scene::kMetresPerMillimetre);
  for (const Eigen::Vector3f& n : mesh.vertexNormals()) appendTriple(out, "vn", n.squaredNorm() < 0.5f ? Eigen::Vector3f::UnitY() : n);
  for (std::uint32_t m = 0; m < sceneMesh.materials.size(); ++m) {
    bool named = false;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      if (scene::materialOf(sceneMesh, t) != m) continue;
      if (!named) out += "usemtl " + materialNames[m] + "\n";
      named = true;
      out += 'f';
      for (const std::uint32_t index : mesh.triangles[t]) {
        const std::uint64_t number = first + index;
        out += ' ';
        text::appendNumber(out, number);
        out += "//";
        text::appendNumber(out, number);
      }
      out += '\n';
    }
  }
}

std::string mtlText(const Scene& scene, const scene::Names& names) {
  std::string out = "# scanstation scene materials: Kd in sRGB, d the opacity\n";
  for (std::size_t i = 0; i < scene.meshes.size(); ++i)
    for (std::size_t m = 0; m < scene.meshes[i].materials.size(); ++m) {
      const auto& c = scene.meshes[i].materials[m].baseColor;
      out += fmt::format("newmtl {}\nKd {:.4f} {:.4f} {:.4f}\nd {:.4f}\nillum 1\n\n", names.materials[i][m], scene::srgb(c[0]),
                         scene::srgb(c[1]), scene::srgb(c[2]), c[3]);
    }
  return out;
}

}  // namespace

Result<SceneObj> sceneToObj(const Scene& scene, std::string_view mtlFileName) {
  if (auto ok = scene::check(scene); !ok) return fail(ok.error().context("obj"));
  const scene::Names names = scene::distinctNames(scene);
  SceneObj out;
  out.obj = "# scanstation scene, in metres (+Y up, the subject facing +Z)\nmtllib " + std::string(mtlFileName) + "\n";
  std::uint64_t first = 1;
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    appendObject(out.obj, scene.meshes[i], names.meshes[i], names.materials[i], first);
    first += scene.meshes[i].mesh->vertices.size();
  }
  out.mtl = mtlText(scene, names);
  return out;
}

Status writeSceneObj(const std::filesystem::path& objPath, const Scene& scene) {
  const std::filesystem::path mtlPath = std::filesystem::path(objPath).replace_extension(".mtl");
  auto texts = sceneToObj(scene, mtlPath.filename().string());
  if (!texts) return fail(texts.error().context(objPath.string()));
  if (Status s = writeFileAtomically(mtlPath, texts->mtl); !s) return s;
  return writeFileAtomically(objPath, texts->obj);
}

}  // namespace scanstation
