#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "scanstation/common/files.hpp"
#include "scanstation/io/mesh_obj.hpp"

namespace scanstation {
namespace fs = std::filesystem;
namespace {

const fs::path kDataDir = fs::path(SCANSTATION_SOURCE_DIR) / "tests" / "data";

using Triangle = std::array<std::uint32_t, 3>;

// Parses text that must be accepted; a rejection fails the test with its message.
TriangleMesh parsed(std::string_view text) {
  auto mesh = parseObj(text, "test");
  EXPECT_TRUE(mesh) << mesh.error().message;
  return mesh.value_or(TriangleMesh{});
}

// The message of text that must be rejected.
std::string rejection(std::string_view text, std::string_view source = "test") {
  auto mesh = parseObj(text, source);
  EXPECT_FALSE(mesh) << "accepted: " << text;
  return mesh ? std::string() : mesh.error().message;
}

constexpr std::string_view kSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

class ObjFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("scanstation-obj-" + std::string(info->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// ---- writing and reading back ------------------------------------------------------------

TEST_F(ObjFileTest, RoundTripKeepsEveryFloatBitForBit) {
  TriangleMesh mesh;
  mesh.vertices = {{0.1f, -1748.1f, 1e-7f},
                   {std::nextafter(1.0f, 2.0f), std::numeric_limits<float>::denorm_min(), -0.0f},
                   {std::numeric_limits<float>::max(), std::numeric_limits<float>::lowest(), 123456.789f},
                   {3.0f, 4.0f, 5.0f}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {3, 2, 1}};
  const fs::path file = dir_ / "mesh.obj";
  ASSERT_TRUE(writeObj(file, mesh, "made by a test\nsecond line"));

  const auto back = readObj(file);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->triangles, mesh.triangles);
  ASSERT_EQ(back->vertices.size(), mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_EQ(std::bit_cast<std::uint32_t>(back->vertices[i][axis]), std::bit_cast<std::uint32_t>(mesh.vertices[i][axis]))
          << "vertex " << i << " axis " << axis;
}

TEST_F(ObjFileTest, WritesHeaderCommentsThenOneBasedFaces) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1.5f, 0, 0}, {0, 2, 0}};
  mesh.triangles = {{0, 1, 2}};
  const fs::path file = dir_ / "mesh.obj";
  ASSERT_TRUE(writeObj(file, mesh, "scanstation test\r\nline two"));
  EXPECT_EQ(readFile(file).value(), "# scanstation test\n# line two\nv 0 0 0\nv 1.5 0 0\nv 0 2 0\nf 1 2 3\n");
}

TEST_F(ObjFileTest, ShippedBodyRoundTripsExactly) {
  const auto body = readObj(kDataDir / "bodies" / "mh_male_average" / "body.obj");
  ASSERT_TRUE(body) << body.error().message;
  const fs::path file = dir_ / "body.obj";
  ASSERT_TRUE(writeObj(file, *body));
  const auto back = readObj(file);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->vertices, body->vertices);
  EXPECT_EQ(back->triangles, body->triangles);
}

TEST_F(ObjFileTest, WriteRefusesMeshesItCouldNotReadBackAndLeavesNothing) {
  const TriangleMesh valid{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}};
  auto outOfRange = valid;
  outOfRange.triangles[0][2] = 3;
  auto notFinite = valid;
  notFinite.vertices[1].y() = std::numeric_limits<float>::quiet_NaN();
  auto repeated = valid;
  repeated.triangles[0] = {0, 1, 1};
  auto empty = valid;
  empty.triangles.clear();
  const fs::path file = dir_ / "refused.obj";
  for (const auto& [mesh, why] : {std::pair{outOfRange, "refers to vertex 3 of 3"}, std::pair{notFinite, "non-finite"},
                                  std::pair{repeated, "repeats a vertex"}, std::pair{empty, "no triangles"}}) {
    const auto written = writeObj(file, mesh);
    ASSERT_FALSE(written) << why;
    EXPECT_EQ(written.error().code, ErrorCode::InvalidInput);
    EXPECT_NE(written.error().message.find(file.string()), std::string::npos) << written.error().message;
    EXPECT_NE(written.error().message.find(why), std::string::npos) << written.error().message;
  }
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(ObjFileTest, MissingFileIsNotFoundAndNamesThePath) {
  const auto mesh = readObj(dir_ / "absent.obj");
  ASSERT_FALSE(mesh);
  EXPECT_EQ(mesh.error().code, ErrorCode::NotFound);
  EXPECT_NE(mesh.error().message.find((dir_ / "absent.obj").string()), std::string::npos);
}

// ---- accepted forms ----------------------------------------------------------------------

TEST(ObjParse, PlainTrianglesAreZeroBased) {
  const auto mesh = parsed("v 1 2 3\nv 4 5 6\nv 7 8 9.5\nf 1 2 3\nf 3 2 1\n");
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3f(7, 8, 9.5f));
  EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {2, 1, 0}}));
}

TEST(ObjParse, AcceptsEverySlashForm) {
  for (const std::string_view face : {"f 1/1 2/2 3/3", "f 1/1/1 2/2/2 3/3/3", "f 1//1 2//2 3//3", "f 1/-1/2 2//-3 3"}) {
    const auto mesh = parsed(std::string(kSquare) + std::string(face) + "\n");
    EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}})) << face;
  }
}

TEST(ObjParse, NegativeIndicesCountBackFromTheLastVertexSoFar) {
  const auto mesh = parsed("v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 0 1 0\nf -4/1 -2 -1//2\n");
  EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
}

TEST(ObjParse, PolygonsAreFanTriangulatedFromTheFirstCorner) {
  const auto quad = parsed(std::string(kSquare) + "f 1 2 3 4\n");
  EXPECT_EQ(quad.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
  const auto pentagon = parsed(std::string(kSquare) + "v 0.5 1.5 0\nf 1 2 3 5 4\n");
  EXPECT_EQ(pentagon.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 4}, {0, 4, 3}}));
}

TEST(ObjParse, CrlfLineEndsAreAccepted) {
  const auto mesh = parsed("# made on Windows\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\n\r\nf 1 2 3\r\n");
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.vertices[1], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(mesh.triangles.size(), 1u);
}

TEST(ObjParse, CommentsBlankLinesAndOtherStatementsAreIgnored) {
  const auto mesh = parsed(
      "# exported by a tool\n"
      "mtllib body.mtl\n"
      "o body\n"
      "\n"
      "   \t\n"
      "v 0 0 0   # the origin\n"
      "v 1 0 0\n"
      "v 0 1 0\n"
      "vn 0 0 1\n"
      "vt 0.5 0.5\n"
      "vp 0.1 0.2\n"
      "g torso\n"
      "usemtl skin\n"
      "s 1\n"
      "l 1 2\n"
      "#f 9 9 9\n"
      "f 1/1/1 2/1/1 3/1/1 # one triangle\n");
  EXPECT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}}));
}

TEST(ObjParse, ExtraVertexValuesAreIgnored) {
  const auto mesh = parsed("v 1 2 3 1.0\nv 4 5 6 0.5 0.25 0.125\nv\t+7\t-8e1\t9\nf 1 2 3\n");
  EXPECT_EQ(mesh.vertices[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(mesh.vertices[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3f(7, -80, 9));
}

TEST(ObjParse, LastLineNeedsNoNewline) {
  EXPECT_EQ(parsed("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3").triangles.size(), 1u);
}

// ---- rejected input ----------------------------------------------------------------------

TEST(ObjParse, MessagesNameTheGivenSourceAndLine) {
  const std::string message = rejection("v 0 0 0\n\nv 1 x 0\n", "upload 7");
  EXPECT_EQ(message.rfind("upload 7:3: ", 0), 0u) << message;
  EXPECT_NE(message.find("'x' is not a number"), std::string::npos) << message;
}

TEST(ObjParse, LongOrUnprintableTokensAreQuotedReadably) {
  const std::string message = rejection(std::string("\x01\xff") + std::string(100, 'a') + "\n");
  EXPECT_NE(message.find("'\\x01\\xffaaaa"), std::string::npos) << message;
  EXPECT_LT(message.size(), 100u) << message;
}

TEST(ObjParse, HugeIndexIsRejected) {
  const std::string message = rejection(std::string(kSquare) + "f 1 2 99999999999999999999\n");
  EXPECT_EQ(message.rfind("test:5: vertex index '99999999999999999999' is out of range: 4 vertices", 0), 0u) << message;
}

struct MalformedCase {
  const char* file;
  int line;  // 0: a problem of the whole file
  const char* what;
};

// Keeps test names readable: "bad_index_obj".
std::string caseName(const ::testing::TestParamInfo<MalformedCase>& info) {
  std::string name = info.param.file;
  for (char& c : name)
    if (c == '.') c = '_';
  return name;
}

class MalformedObj : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedObj, IsRejectedNamingFileLineAndProblem) {
  const MalformedCase& c = GetParam();
  const fs::path file = kDataDir / "malformed" / "obj" / c.file;
  ASSERT_TRUE(fs::exists(file)) << file;
  const auto mesh = readObj(file);
  ASSERT_FALSE(mesh) << c.file << " was accepted";
  EXPECT_EQ(mesh.error().code, ErrorCode::InvalidInput);
  const std::string prefix = file.string() + (c.line > 0 ? ":" + std::to_string(c.line) : std::string()) + ": ";
  EXPECT_EQ(mesh.error().message.rfind(prefix, 0), 0u) << mesh.error().message;
  EXPECT_NE(mesh.error().message.find(c.what), std::string::npos) << mesh.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    SampleFiles, MalformedObj,
    ::testing::Values(MalformedCase{"empty.obj", 0, "no triangles (0 vertices"},
                      MalformedCase{"comments_only.obj", 0, "no triangles"},
                      MalformedCase{"no_faces.obj", 0, "no triangles (3 vertices"},
                      MalformedCase{"truncated.obj", 6, "vertex has 2 coordinate(s)"},
                      MalformedCase{"truncated_face.obj", 7, "face has 2 vertex(es)"},
                      MalformedCase{"bad_index.obj", 5, "vertex index 7 is out of range: 3 vertices"},
                      MalformedCase{"zero_index.obj", 5, "vertex index 0 is invalid"},
                      MalformedCase{"negative_out_of_range.obj", 5, "vertex index -4 is out of range: 3 vertices"},
                      MalformedCase{"nan.obj", 3, "'nan' is not finite"},
                      MalformedCase{"inf.obj", 4, "'-inf' is not finite"},
                      MalformedCase{"float_overflow.obj", 3, "'1e400' is out of range"},
                      MalformedCase{"not_a_number.obj", 3, "vertex value 2 'abc' is not a number"},
                      MalformedCase{"short_vertex.obj", 3, "vertex has 2 coordinate(s)"},
                      MalformedCase{"two_vertex_face.obj", 5, "face has 2 vertex(es)"},
                      MalformedCase{"repeated_vertex.obj", 6, "face repeats vertex 2"},
                      MalformedCase{"bad_corner.obj", 5, "face vertex '1/1/1/1' is not of the form"},
                      MalformedCase{"unknown_statement.obj", 6, "unknown statement 'cstype'"},
                      MalformedCase{"text_garbage.obj", 1, "unknown statement 'This'"},
                      MalformedCase{"binary_junk.obj", 1, "unknown statement '\\x89PNG'"}),
    caseName);

// ---- the shipped bodies ------------------------------------------------------------------

class ShippedBody : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedBody, LoadsWithTheCountsAndBoundsOfItsBodyJson) {
  const fs::path folder = kDataDir / "bodies" / GetParam();
  const auto jsonText = readFile(folder / "body.json");
  ASSERT_TRUE(jsonText) << jsonText.error().message;
  const auto info = nlohmann::json::parse(*jsonText);

  const auto mesh = readObj(folder / "body.obj");
  ASSERT_TRUE(mesh) << mesh.error().message;
  EXPECT_EQ(mesh->vertices.size(), info.at("mesh").at("vertices").get<std::size_t>());
  EXPECT_EQ(mesh->triangles.size(), info.at("mesh").at("triangles").get<std::size_t>());
  EXPECT_TRUE(mesh->validate());

  const AxisAlignedBox box = mesh->bounds();
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(box.min[axis], info.at("bbox_min_mm").at(axis).get<double>(), 0.1) << "axis " << axis;
    EXPECT_NEAR(box.max[axis], info.at("bbox_max_mm").at(axis).get<double>(), 0.1) << "axis " << axis;
  }
}

INSTANTIATE_TEST_SUITE_P(Bodies, ShippedBody, ::testing::Values("mh_male_average", "mh_female_average", "mh_male_heavy_older"),
                         [](const ::testing::TestParamInfo<const char*>& body) { return std::string(body.param); });

}  // namespace
}  // namespace scanstation
