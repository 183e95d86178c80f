// A garment's folder written and read back, and the malformed files it must refuse; a body
// folder's files likewise.

#include <gtest/gtest.h>

#include <filesystem>

#include "scanstation/body/body_files.hpp"
#include "scanstation/body/semantic_body.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/garment/garment_files.hpp"
#include "test_recording.hpp"

namespace scanstation::garment {
namespace {

namespace fs = std::filesystem;

Garment smallGarment() {
  Garment g;
  g.name = "shorts";
  g.parameters = {{"ease", 15}, {"waist", 1000}};
  g.mesh.vertices = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {0, 0, 100}};
  g.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  g.faceParts = {body::BodyPart::Torso, body::BodyPart::LeftLeg};
  return g;
}

TEST(GarmentFiles, WrittenAndReadBack) {
  test::TempFolder dir;
  ASSERT_TRUE(writeGarmentFiles(smallGarment(), {"bodies/anna", std::string("garments/trousers")}, dir.path()));
  const Garment back = readGarment(dir.path()).value();
  EXPECT_EQ(back.name, "shorts");
  EXPECT_EQ(back.parameters.at("waist"), 1000);
  EXPECT_EQ(back.mesh.triangles, smallGarment().mesh.triangles);
  EXPECT_EQ(back.faceParts, smallGarment().faceParts);
  EXPECT_EQ(back.mesh.vertices[1], Eigen::Vector3f(100, 0, 0));
}

class GarmentFilesRefuse : public testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(GarmentFilesRefuse, AMalformedFileWithItsReason) {
  test::TempFolder dir;
  ASSERT_TRUE(writeGarmentFiles(smallGarment(), {"b", {}}, dir.path()));
  const auto& [file, damage] = GetParam();
  std::string text = readFile(dir.path() / file).value();
  if (damage == "truncate") text.resize(text.size() - 5);
  else if (damage == "not json") text = "{\"format\": ";
  else if (damage == "version 2") text.replace(text.find("\"version\": 1"), 12, "\"version\": 2");
  else if (damage == "no name") text.replace(text.find("\"name\""), 6, "\"nome\"");
  else if (damage == "body ply") text.replace(text.find("scanstation-garment"), 19, "scanstation-body");
  ASSERT_TRUE(writeFileAtomically(dir.path() / file, text));
  auto read = readGarment(dir.path());
  ASSERT_FALSE(read) << damage;
  EXPECT_NE(read.error().message.find(file), std::string::npos) << "names the file: " << read.error().message;
}
INSTANTIATE_TEST_SUITE_P(Damage, GarmentFilesRefuse,
                         testing::Values(std::pair{"garment.ply", "truncate"}, std::pair{"garment.ply", "body ply"},
                                         std::pair{"garment.json", "not json"}, std::pair{"garment.json", "version 2"},
                                         std::pair{"garment.json", "no name"}));

TEST(GarmentFiles, MissingFolderIsNotFound) {
  auto read = readGarment("/nonexistent/garment");
  ASSERT_FALSE(read);
  EXPECT_EQ(read.error().code, ErrorCode::NotFound);
}

TEST(BodyFiles, ABodyFolderReadsBackAsWritten) {
  const TriangleMesh mesh = readObj(SCANSTATION_SOURCE_DIR "/tests/data/bodies/mh_female_average/body.obj").value();
  const body::SemanticBody written = body::buildSemanticBody(*body::meshSections(mesh).value(), {}).value();
  test::TempFolder dir;
  ASSERT_TRUE(body::writeSemanticBody(written, dir.path() / "body"));
  const body::StoredBody read = body::readSemanticBody(dir.path() / "body").value();
  EXPECT_EQ(read.surface.mesh.triangles, written.surface.mesh.triangles);
  EXPECT_EQ(read.surface.faceParts, written.surface.faceParts);
  EXPECT_NEAR(read.levels.crotch, written.segmentation.crotchY, 0.05f);
  ASSERT_EQ(read.measurements.girths.size(), written.measurements.girths.size());
  for (const body::Girth& g : written.measurements.girths) {
    const body::Girth* back = read.measurements.girth(g.name);
    ASSERT_NE(back, nullptr) << g.name;
    EXPECT_EQ(back->part, g.part) << g.name;
    EXPECT_NEAR(back->value, g.value, 0.05f) << g.name;
  }
}

TEST(BodyFiles, AGirthOfNoKnownPartIsRefused) {
  const TriangleMesh mesh = readObj(SCANSTATION_SOURCE_DIR "/tests/data/bodies/mh_female_average/body.obj").value();
  const body::SemanticBody written = body::buildSemanticBody(*body::meshSections(mesh).value(), {}).value();
  test::TempFolder dir;
  ASSERT_TRUE(body::writeSemanticBody(written, dir.path() / "body"));
  std::string text = readFile(dir.path() / "body/measurements.json").value();
  const std::string leg = "\"part\": \"left_leg\"";
  text.replace(text.find(leg), leg.size(), "\"part\": \"tail_fin\"");
  ASSERT_TRUE(writeFileAtomically(dir.path() / "body/measurements.json", text));
  auto read = body::readSemanticBody(dir.path() / "body");
  ASSERT_FALSE(read);
  EXPECT_NE(read.error().message.find("'tail_fin' is not a body part"), std::string::npos) << read.error().message;
}

TEST(BodyFiles, LabelledPlyOutOfRangeIndexOrPartIsRefused) {
  Garment g = smallGarment();
  g.mesh.triangles[1] = {0, 2, 9};
  auto bad = body::parseLabelledMeshPly(body::labelledMeshToPly(g.mesh, g.faceParts, "scanstation-body"), "b.ply", "scanstation-body");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("face 1"), std::string::npos) << bad.error().message;
  g = smallGarment();
  g.faceParts[0] = body::BodyPart(99);
  EXPECT_FALSE(body::parseLabelledMeshPly(body::labelledMeshToPly(g.mesh, g.faceParts, "scanstation-body"), "b.ply", "scanstation-body"));
  EXPECT_FALSE(body::parseLabelledMeshPly("ply\nformat ascii 1.0\n", "b.ply", "scanstation-body"));
}

TEST(BodyFiles, FolderWithoutItsDocumentsIsRefused) {
  test::TempFolder dir;
  Garment g = smallGarment();
  ASSERT_TRUE(writeFileAtomically(dir.path() / "body.ply", body::labelledMeshToPly(g.mesh, g.faceParts, "scanstation-body")));
  auto read = body::readSemanticBody(dir.path());
  ASSERT_FALSE(read);
  EXPECT_NE(read.error().message.find("semantic.json"), std::string::npos) << read.error().message;
}

}  // namespace
}  // namespace scanstation::garment
