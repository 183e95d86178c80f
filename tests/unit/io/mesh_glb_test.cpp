// The glb writer, read back by an independent reader (tinygltf) and checked byte by byte
// where the specification is strict: chunk alignment, POSITION's min and max, metres.

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cstring>

#include "scanstation/io/mesh_glb.hpp"
#include "test_meshes.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace {

std::uint32_t wordAt(const std::string& bytes, std::size_t offset) {
  std::uint32_t word = 0;
  std::memcpy(&word, bytes.data() + offset, 4);
  return word;
}

// An icosphere of radius 1000 mm, its upper half in one material and its lower in another.
struct TwoToneSphere {
  TriangleMesh mesh = [] {
    TriangleMesh m = test::icosphere(2);
    for (auto& v : m.vertices) v *= 1000.0f;
    return m;
  }();
  GlbScene scene() const {
    GlbScene s{"sphere", &mesh, {}, {{"upper", {1, 0, 0, 1}}, {"lower", {0, 0, 1, 1}}, {"unused", {0, 1, 0, 1}}}};
    for (const auto& t : mesh.triangles) s.triangleMaterials.push_back(mesh.vertices[t[0]].y() >= 0 ? 0 : 1);
    return s;
  }
};

TEST(MeshGlb, ChunksAreAlignedAndTheLengthsAddUp) {
  TwoToneSphere sphere;
  const std::string glb = meshToGlb(sphere.scene()).value();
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

TEST(MeshGlb, ReadsBackInMetresWithOnePrimitivePerUsedMaterial) {
  TwoToneSphere sphere;
  const std::string glb = meshToGlb(sphere.scene()).value();
  tinygltf::TinyGLTF reader;
  tinygltf::Model model;
  std::string error, warning;
  ASSERT_TRUE(reader.LoadBinaryFromMemory(&model, &error, &warning, reinterpret_cast<const unsigned char*>(glb.data()),
                                          unsigned(glb.size())))
      << error;
  EXPECT_TRUE(warning.empty()) << warning;
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.materials.size(), 3u);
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

TEST(MeshGlb, RefusesMaterialsThatDoNotFit) {
  TwoToneSphere sphere;
  GlbScene scene = sphere.scene();
  scene.triangleMaterials.back() = 7;
  EXPECT_TRUE(test::failsWith(meshToGlb(scene), ErrorCode::InvalidInput, {"triangle", "material 7"}));
  scene.triangleMaterials.pop_back();
  EXPECT_TRUE(test::failsWith(meshToGlb(scene), ErrorCode::InvalidInput, {"material indices"}));
  TriangleMesh empty;
  EXPECT_TRUE(test::failsWith(meshToGlb({"empty", &empty, {}, {}}), ErrorCode::InvalidInput, {"no triangles"}));
}

}  // namespace
}  // namespace scanstation
