// The scene writers: the glb read back by an independent reader (tinygltf) and checked byte by
// byte where the specification is strict (chunk alignment, POSITION's min and max, metres); the
// OBJ read back by the project's reader, with its MTL; the PLY's header and its bytes.

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cstring>
#include <filesystem>

#include "scanstation/common/files.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/io/scene_export.hpp"
#include "test_meshes.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace {

std::uint32_t wordAt(const std::string& bytes, std::size_t offset) {
  std::uint32_t word = 0;
  std::memcpy(&word, bytes.data() + offset, 4);
  return word;
}

// The glb read back by an independent reader, which must neither fail nor warn.
tinygltf::Model readGlb(const std::string& glb) {
  tinygltf::TinyGLTF reader;
  tinygltf::Model model;
  std::string error, warning;
  EXPECT_TRUE(reader.LoadBinaryFromMemory(&model, &error, &warning, reinterpret_cast<const unsigned char*>(glb.data()),
                                          unsigned(glb.size())))
      << error;
  EXPECT_TRUE(warning.empty()) << warning;
  return model;
}

// An icosphere of radius 1000 mm, its upper half in one material and its lower in another.
struct TwoToneSphere {
  TriangleMesh mesh = [] {
    TriangleMesh m = test::icosphere(2);
    for (auto& v : m.vertices) v *= 1000.0f;
    return m;
  }();
  SceneMesh sceneMesh() const {
    SceneMesh s{"sphere", &mesh, {{"upper", {1, 0, 0, 1}}, {"lower", {0, 0, 1, 1}}, {"unused", {0, 1, 0, 1}}}, {}};
    for (const auto& t : mesh.triangles) s.triangleMaterials.push_back(mesh.vertices[t[0]].y() >= 0 ? 0 : 1);
    return s;
  }
  Scene scene() const { return {{sceneMesh()}}; }
};

TEST(SceneGlb, ChunksAreAlignedAndTheLengthsAddUp) {
  TwoToneSphere sphere;
  const std::string glb = sceneToGlb(sphere.scene()).value();
  ASSERT_GE(glb.size(), 28u);
  EXPECT_EQ(wordAt(glb, 0), 0x46546C67u);
  EXPECT_EQ(wordAt(glb, 4), 2u);
  EXPECT_EQ(wordAt(glb, 8), glb.size());
  const std::uint32_t jsonLength = wordAt(glb, 12);
  EXPECT_EQ(jsonLength % 4, 0u);
  EXPECT_EQ(wordAt(glb, 16), 0x4E4F534Au);
  const std::size_t bin = 20 + jsonLength;
  const std::uint32_t binLength = wordAt(glb, bin);
  EXPECT_EQ(binLength % 4, 0u);
  EXPECT_EQ(wordAt(glb, bin + 4), 0x004E4942u);
  EXPECT_EQ(bin + 8 + binLength, glb.size());
}

TEST(SceneGlb, ReadsBackInMetresWithOnePrimitivePerUsedMaterial) {
  TwoToneSphere sphere;
  const tinygltf::Model model = readGlb(sceneToGlb(sphere.scene()).value());
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.materials.size(), 2u) << "the unused material is left out";
  const auto& primitives = model.meshes[0].primitives;
  ASSERT_EQ(primitives.size(), 2u) << "the unused material gets no (empty) primitive";
  std::size_t indices = 0;
  for (const auto& p : primitives) indices += model.accessors[p.indices].count;
  EXPECT_EQ(indices, 3 * sphere.mesh.triangles.size());

  const auto& position = model.accessors[primitives[0].attributes.at("POSITION")];
  ASSERT_EQ(position.minValues.size(), 3u);
  ASSERT_EQ(position.maxValues.size(), 3u);
  EXPECT_EQ(position.count, sphere.mesh.vertices.size());
  const auto& view = model.bufferViews[position.bufferView];
  const float* xyz = reinterpret_cast<const float*>(model.buffers[view.buffer].data.data() + view.byteOffset);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(position.maxValues[axis], 1.0, 1e-3) << "radius 1000 mm is 1 m";
    EXPECT_NEAR(position.minValues[axis], -1.0, 1e-3);
    float lowest = xyz[axis], highest = xyz[axis];
    for (std::size_t v = 0; v < position.count; ++v) {
      lowest = std::min(lowest, xyz[3 * v + axis]);
      highest = std::max(highest, xyz[3 * v + axis]);
    }
    EXPECT_EQ(float(position.minValues[axis]), lowest) << "min must be the data's own, exactly";
    EXPECT_EQ(float(position.maxValues[axis]), highest);
  }
}

TEST(SceneGlb, RefusesMaterialsThatDoNotFit) {
  TwoToneSphere sphere;
  Scene scene = sphere.scene();
  scene.meshes[0].triangleMaterials.back() = 7;
  EXPECT_TRUE(test::failsWith(sceneToGlb(scene), ErrorCode::InvalidInput, {"mesh 'sphere'", "triangle", "material 7"}));
  scene.meshes[0].triangleMaterials.pop_back();
  EXPECT_TRUE(test::failsWith(sceneToGlb(scene), ErrorCode::InvalidInput, {"material indices"}));
  TriangleMesh empty;
  EXPECT_TRUE(test::failsWith(sceneToGlb({{{"empty", &empty, {{"grey"}}, {}}}}), ErrorCode::InvalidInput, {"'empty'", "no triangles"}));
  EXPECT_TRUE(test::failsWith(sceneToGlb({}), ErrorCode::InvalidInput, {"no meshes"}));
  EXPECT_TRUE(test::failsWith(sceneToObj({{{"bare", &sphere.mesh, {}, {}}}}, "x.mtl"), ErrorCode::InvalidInput, {"'bare'", "no material"}));
  EXPECT_TRUE(test::failsWith(sceneToPly(scene), ErrorCode::InvalidInput, {"material indices"}));
}

// A body-like sphere with two parts and two "garments" (shells around it), the second named
// like the first: what `dress` and the daemon export.
struct DressedSphere {
  TwoToneSphere body;
  TriangleMesh shell = [] {
    TriangleMesh m = test::icosphere(1);
    for (auto& v : m.vertices) v *= 1100.0f;
    return m;
  }();
  Scene scene() const {
    SceneMesh b = body.sceneMesh();
    b.name = "body";
    return {{b, {"t_shirt", &shell, {{"t_shirt", {0.9f, 0.1f, 0.1f, 1}}}, {}},
             {"t_shirt", &shell, {{"t_shirt", {0.1f, 0.1f, 0.9f, 1}}}, {}}}};
  }
};

TEST(SceneGlb, EachMeshIsItsOwnNamedNodeWithItsOwnMaterials) {
  DressedSphere dressed;
  const tinygltf::Model model = readGlb(sceneToGlb(dressed.scene()).value());
  ASSERT_EQ(model.nodes.size(), 3u);
  ASSERT_EQ(model.scenes.at(0).nodes.size(), 3u);
  EXPECT_EQ(model.nodes[0].name, "body");
  EXPECT_EQ(model.nodes[1].name, "t_shirt");
  EXPECT_EQ(model.nodes[2].name, "t_shirt_2") << "names are made distinct";
  ASSERT_EQ(model.meshes.size(), 3u);
  for (std::size_t n = 0; n < 3; ++n) EXPECT_EQ(model.meshes[std::size_t(model.nodes[n].mesh)].name, model.nodes[n].name);
  ASSERT_EQ(model.materials.size(), 4u);  // upper, lower, and one per garment
  EXPECT_EQ(model.materials[2].name, "t_shirt");
  EXPECT_EQ(model.materials[3].name, "t_shirt_2");
  EXPECT_DOUBLE_EQ(model.materials[3].pbrMetallicRoughness.baseColorFactor[2], double(0.9f));
  const auto& shirt = model.meshes[1].primitives.at(0);
  EXPECT_EQ(model.accessors[shirt.attributes.at("POSITION")].count, dressed.shell.vertices.size());
  EXPECT_EQ(model.accessors[shirt.indices].count, 3 * dressed.shell.triangles.size());
  // Smooth normals: on a sphere each vertex's normal is (nearly) its direction from the centre.
  const auto& normals = model.accessors[shirt.attributes.at("NORMAL")];
  const auto& view = model.bufferViews[normals.bufferView];
  const float* n = reinterpret_cast<const float*>(model.buffers[0].data.data() + view.byteOffset);
  for (std::size_t v = 0; v < normals.count; ++v) {
    const Eigen::Vector3f normal(n[3 * v], n[3 * v + 1], n[3 * v + 2]);
    EXPECT_NEAR(normal.norm(), 1.0f, 1e-5f);
    EXPECT_GT(normal.dot(dressed.shell.vertices[v].normalized()), 0.98f) << "vertex " << v;
  }
}

TEST(SceneObj, ReadsBackInMetresWithAnObjectAndMaterialsPerMesh) {
  DressedSphere dressed;
  const test::TempFolder dir;
  const std::filesystem::path obj = dir.path() / "scene.obj";
  ASSERT_TRUE(writeSceneObj(obj, dressed.scene()));
  const std::string text = readFile(obj).value();
  EXPECT_NE(text.find("mtllib scene.mtl\n"), std::string::npos);
  for (const char* line : {"o body\n", "o t_shirt\n", "o t_shirt_2\n", "usemtl upper\n", "usemtl lower\n", "usemtl t_shirt_2\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line;
  EXPECT_EQ(text.find("usemtl unused"), std::string::npos);
  const std::string mtl = readFile(dir.path() / "scene.mtl").value();
  for (const char* line : {"newmtl upper\nKd 1.0000 0.0000 0.0000\n", "newmtl t_shirt_2\n"})
    EXPECT_NE(mtl.find(line), std::string::npos) << line;

  const TriangleMesh back = parseObj(text, "scene.obj").value();
  const std::size_t bodyVertices = dressed.body.mesh.vertices.size(), shellVertices = dressed.shell.vertices.size();
  ASSERT_EQ(back.vertices.size(), bodyVertices + 2 * shellVertices);
  ASSERT_EQ(back.triangles.size(), dressed.body.mesh.triangles.size() + 2 * dressed.shell.triangles.size());
  EXPECT_FLOAT_EQ(back.vertices[3].x(), dressed.body.mesh.vertices[3].x() * 0.001f);
  EXPECT_FLOAT_EQ(back.vertices[bodyVertices + shellVertices + 5].y(), dressed.shell.vertices[5].y() * 0.001f);
  // The last object's faces refer to its own vertices, past the others'.
  const auto& last = back.triangles.back();
  EXPECT_EQ(last[0], dressed.shell.triangles.back()[0] + bodyVertices + shellVertices);
}

TEST(ScenePly, HasEveryMeshWithFaceColours) {
  DressedSphere dressed;
  const std::string ply = sceneToPly(dressed.scene()).value();
  const std::size_t end = ply.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = ply.substr(0, end);
  const std::size_t vertices = dressed.body.mesh.vertices.size() + 2 * dressed.shell.vertices.size();
  const std::size_t faces = dressed.body.mesh.triangles.size() + 2 * dressed.shell.triangles.size();
  EXPECT_NE(header.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(header.find("element vertex " + std::to_string(vertices) + "\n"), std::string::npos);
  EXPECT_NE(header.find("element face " + std::to_string(faces) + "\n"), std::string::npos);
  EXPECT_NE(header.find("comment mesh t_shirt_2 "), std::string::npos);
  const std::size_t data = end + 11;
  ASSERT_EQ(ply.size(), data + 12 * vertices + 16 * faces);
  // The last face: three corners into the second shirt's vertices, and its colour (0.1, 0.1, 0.9 linear: 89, 89, 243 in sRGB).
  const std::size_t lastFace = ply.size() - 16;
  EXPECT_EQ(std::uint8_t(ply[lastFace]), 3);
  EXPECT_EQ(wordAt(ply, lastFace + 1), dressed.shell.triangles.back()[0] + vertices - dressed.shell.vertices.size());
  EXPECT_EQ(std::uint8_t(ply[lastFace + 13]), 89);
  EXPECT_EQ(std::uint8_t(ply[lastFace + 15]), 243);
}

}  // namespace
}  // namespace scanstation
