#pragma once
// A scene of named meshes (a body and the garments on it) for export: glTF 2.0 binary (.glb,
// for browsers and three.js), OBJ with its MTL, and binary PLY. Every format is in metres,
// glTF's unit, converted from the project's millimetres; the axes already agree (+Y up, the
// subject facing +Z).
//
// Each mesh keeps its name (a glb node and mesh, an OBJ object) and its materials (a body's
// parts, a garment's colour). Names are made distinct within the scene (a second "t_shirt"
// becomes "t_shirt_2") and blanks become '_', so that OBJ and MTL can name them.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

struct SceneMaterial {
  std::string name;
  std::array<float, 4> baseColor{0.8f, 0.8f, 0.8f, 1.0f};  // linear RGBA, 0..1
};

struct SceneMesh {
  std::string name;
  const TriangleMesh* mesh = nullptr;  // in millimetres; not owned
  std::vector<SceneMaterial> materials;
  std::vector<std::uint32_t> triangleMaterials;  // per triangle, into materials; empty: all the first
};

struct Scene {
  std::vector<SceneMesh> meshes;
};

// The .glb file's bytes: a node and a mesh per scene mesh, a primitive per material it uses,
// POSITION (with min and max) and smooth per-vertex NORMAL per mesh. Unused materials are left
// out (the glTF validator warns of unused objects). Fails on an empty scene, an empty or invalid
// mesh, a mesh without materials, or a material index out of range; the message names the mesh.
Result<std::string> sceneToGlb(const Scene& scene);

// The OBJ text (an `o` and `g` per mesh, `vn` smooth normals, `usemtl` per material, `mtllib
// mtlFileName`) and the MTL text it refers to (Kd the material's colour in sRGB, d its alpha).
struct SceneObj {
  std::string obj;
  std::string mtl;
};
Result<SceneObj> sceneToObj(const Scene& scene, std::string_view mtlFileName);
// Writes `objPath` and the MTL beside it (the same name, extension .mtl), each atomically; the
// MTL first, so that an OBJ on disk never names a missing MTL.
Status writeSceneObj(const std::filesystem::path& objPath, const Scene& scene);

// Binary little-endian PLY of the whole scene: float x y z per vertex, each face with its
// material's colour (uchar red green blue, sRGB); a comment per mesh names it and its faces.
Result<std::string> sceneToPly(const Scene& scene);

}  // namespace scanstation
