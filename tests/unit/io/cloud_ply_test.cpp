#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "scanstation/common/files.hpp"
#include "scanstation/io/cloud_ply.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace fs = std::filesystem;
namespace {

using test::failsWith;
using test::PrintTo;

const fs::path kMalformedDir = fs::path(SCANSTATION_SOURCE_DIR) / "tests" / "data" / "malformed" / "ply";

std::uint32_t bitsOf(float value) { return std::bit_cast<std::uint32_t>(value); }

void expectBitIdentical(const Eigen::Vector3f& got, const Eigen::Vector3f& want, const std::string& what) {
  for (int axis = 0; axis < 3; ++axis) EXPECT_EQ(bitsOf(got[axis]), bitsOf(want[axis])) << what << " axis " << axis;
}

void expectSameCloud(const PointCloud& got, const PointCloud& want) {
  EXPECT_EQ(got.heads, want.heads);
  ASSERT_EQ(got.points.size(), want.points.size());
  for (std::size_t i = 0; i < want.points.size(); ++i) {
    const std::string where = "point " + std::to_string(i);
    expectBitIdentical(got.points[i].position, want.points[i].position, where + " position");
    expectBitIdentical(got.points[i].normal, want.points[i].normal, where + " normal");
    EXPECT_EQ(bitsOf(got.points[i].confidence), bitsOf(want.points[i].confidence)) << where;
    EXPECT_EQ(got.points[i].head, want.points[i].head) << where;
  }
}

CloudPoint point(Eigen::Vector3f position, Eigen::Vector3f normal, float confidence, std::uint8_t head) {
  return CloudPoint{position, normal, confidence, head};
}

// Awkward floats first, then a regular spread over every head.
PointCloud sampleCloud(std::size_t regularPoints = 1000) {
  using Limits = std::numeric_limits<float>;
  PointCloud cloud;
  cloud.heads = {"front-low", "front-mid", "back-high"};
  cloud.points = {
      point({0.1f, -1748.1f, 1e-7f}, {0, 0, 1}, 1, 0),
      point({Limits::denorm_min(), -0.0f, std::nextafter(1.0f, 2.0f)}, {-0.0f, 1, 0}, 0, 1),
      point({Limits::max(), Limits::lowest(), Limits::min()}, {0.6f, 0.8f, 0}, 0.5f, 2),
  };
  for (std::size_t i = 0; i < regularPoints; ++i) {
    const float t = static_cast<float>(i) * 0.01f;
    cloud.points.push_back(point({std::sin(t) * 300, t * 1.7f, std::cos(t) * 200}, {std::sin(t), 0, std::cos(t)},
                                 static_cast<float>(i % 101) / 100, static_cast<std::uint8_t>(i % 3)));
  }
  return cloud;
}

// Parses bytes that must be accepted; a rejection fails the test with its message.
PointCloud parsed(std::string_view bytes) {
  auto cloud = parseCloudPly(bytes, "test");
  EXPECT_TRUE(cloud) << cloud.error().message;
  return cloud.value_or(PointCloud{});
}

// Little-endian binary values appended to PLY bytes.
template <typename T>
void append(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

// ---- writing and reading back --------------------------------------------------------------

TEST(CloudPlyFile, RoundTripIsBitExact) {
  const test::TempFolder folder;
  const PointCloud cloud = sampleCloud();
  const fs::path file = folder.path() / "cloud.ply";
  ASSERT_TRUE(writeCloudPly(file, cloud));
  const auto back = readCloudPly(file);
  ASSERT_TRUE(back) << back.error().message;
  expectSameCloud(*back, cloud);
}

TEST(CloudPlyFile, WritesTheDocumentedHeaderThenPackedRecords) {
  const test::TempFolder folder;
  PointCloud cloud;
  cloud.heads = {"front-low", "front-mid"};
  cloud.points = {point({1, 2, 3}, {0, 0, 1}, 0.25f, 1), point({-4, 5.5f, 6}, {1, 0, 0}, 1, 0)};
  const fs::path file = folder.path() / "cloud.ply";
  ASSERT_TRUE(writeCloudPly(file, cloud));

  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment scanstation-cloud version 1\n"
      "comment head 0 front-low\ncomment head 1 front-mid\nelement vertex 2\n"
      "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "property float confidence\nproperty uchar head\nend_header\n";
  std::string records;
  for (const CloudPoint& p : cloud.points) {
    for (const float value :
         {p.position.x(), p.position.y(), p.position.z(), p.normal.x(), p.normal.y(), p.normal.z(), p.confidence})
      append(records, value);
    append(records, p.head);
  }
  ASSERT_EQ(records.size(), 2u * 29u);
  EXPECT_EQ(readFile(file).value(), header + records);
}

TEST(CloudPlyFile, EmptyCloudRoundTrips) {
  const test::TempFolder folder;
  for (const PointCloud& cloud : {PointCloud{{}, {"front-low", "back-mid"}}, PointCloud{}}) {
    const fs::path file = folder.path() / "empty.ply";
    ASSERT_TRUE(writeCloudPly(file, cloud));
    const auto back = readCloudPly(file);
    ASSERT_TRUE(back) << back.error().message;
    expectSameCloud(*back, cloud);
  }
}

TEST(CloudPlyFile, OverwritesAnExistingFile) {
  const test::TempFolder folder;
  const fs::path file = folder.path() / "cloud.ply";
  ASSERT_TRUE(writeCloudPly(file, sampleCloud(10)));
  const PointCloud smaller = sampleCloud(0);
  ASSERT_TRUE(writeCloudPly(file, smaller));
  const auto back = readCloudPly(file);
  ASSERT_TRUE(back) << back.error().message;
  expectSameCloud(*back, smaller);
}

TEST(CloudPlyFile, WriteRefusesWhatCouldNotBeReadBackAndLeavesNothing) {
  const PointCloud valid = sampleCloud(3);
  auto headOutOfRange = valid;
  headOutOfRange.points[4].head = 3;
  auto tooManyHeads = valid;
  tooManyHeads.heads.resize(257, "spare");
  auto emptyId = valid;
  emptyId.heads[1].clear();
  auto spacedId = valid;
  spacedId.heads[2] = "back high";
  auto newlineId = valid;
  newlineId.heads[0] = "front\nlow";
  auto nanPosition = valid;
  nanPosition.points[2].position.y() = std::numeric_limits<float>::quiet_NaN();
  auto infiniteNormal = valid;
  infiniteNormal.points[1].normal.z() = -std::numeric_limits<float>::infinity();
  auto nanConfidence = valid;
  nanConfidence.points[5].confidence = std::numeric_limits<float>::quiet_NaN();
  auto noHeads = valid;
  noHeads.heads.clear();

  const test::TempFolder folder;
  const fs::path file = folder.path() / "refused.ply";
  for (const auto& [cloud, why] :
       {std::pair{headOutOfRange, "point 4 has head 3, but the cloud has 3 head(s)"},
        std::pair{tooManyHeads, "257 heads, more than the 256"}, std::pair{emptyId, "head 1 id '' is empty"},
        std::pair{spacedId, "head 2 id 'back high' is empty or holds white space"},
        std::pair{newlineId, "head 0 id 'front\\x0alow'"}, std::pair{nanPosition, "point 2 has a non-finite position"},
        std::pair{infiniteNormal, "point 1 has a non-finite normal"},
        std::pair{nanConfidence, "point 5 has a non-finite confidence"},
        std::pair{noHeads, "point 0 has head 0, but the cloud has 0 head(s)"}}) {
    EXPECT_TRUE(failsWith(writeCloudPly(file, cloud), ErrorCode::InvalidInput,
                          {file.string() + ": cannot write cloud PLY: ", why}));
  }
  EXPECT_TRUE(folder.empty());
}

TEST(CloudPlyFile, MissingFileIsNotFoundAndNamesThePath) {
  const test::TempFolder folder;
  const fs::path file = folder.path() / "absent.ply";
  EXPECT_TRUE(failsWith(readCloudPly(file), ErrorCode::NotFound, {file.string()}));
}

// ---- what other tools write ----------------------------------------------------------------

TEST(CloudPlyParse, AsciiWithExtraPropertiesInAnotherOrderAndOtherElements) {
  const auto cloud = parsed(
      "ply\n"
      "format ascii 1.0\n"
      "comment made by a point-cloud tool\n"
      "comment head 0 left-low\n"
      "comment head 1 right-high\n"
      "obj_info generated for a test\n"
      "element camera 1\n"
      "property float view_px\n"
      "property float view_py\n"
      "element vertex 3\n"
      "property uchar red\n"
      "property double z\n"
      "property float confidence\n"
      "property float nz\n"
      "property float x\n"
      "property uchar head\n"
      "property float quality\n"
      "property float y\n"
      "property int ny\n"
      "property float nx\n"
      "element face 2\n"
      "property list uchar int vertex_indices\n"
      "property uchar flags\n"
      "end_header\n"
      "0.5 0.25\n"
      "255 3 0.5 1 1 1 7.5 2 0 0\n"
      "0 -6.25e1 0.125 0 +4 0 -1 5 1 0.5\n"
      "12 9 1 -1 7 1 0 8 0 0\n"
      "3 0 1 2 0\n"
      "4 0 1 2 1 1\n");
  EXPECT_EQ(cloud.heads, (std::vector<std::string>{"left-low", "right-high"}));
  ASSERT_EQ(cloud.points.size(), 3u);
  EXPECT_EQ(cloud.points[0].position, Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(cloud.points[0].normal, Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(cloud.points[0].confidence, 0.5f);
  EXPECT_EQ(cloud.points[0].head, 1);
  EXPECT_EQ(cloud.points[1].position, Eigen::Vector3f(4, 5, -62.5f));
  EXPECT_EQ(cloud.points[1].normal, Eigen::Vector3f(0.5f, 1, 0));
  EXPECT_EQ(cloud.points[1].confidence, 0.125f);
  EXPECT_EQ(cloud.points[1].head, 0);
  EXPECT_EQ(cloud.points[2].position, Eigen::Vector3f(7, 8, 9));
  EXPECT_EQ(cloud.points[2].normal, Eigen::Vector3f(0, 0, -1));
  EXPECT_EQ(cloud.points[2].head, 1);
}

TEST(CloudPlyParse, BinaryWithDoubleCoordinatesAndAFaceListAfterTheVertices) {
  std::string bytes =
      "ply\r\n"
      "format binary_little_endian 1.0\r\n"
      "comment VCGLIB generated\r\n"
      "element material 1\r\n"
      "property uchar r\r\n"
      "property ushort shininess\r\n"
      "element vertex 3\r\n"
      "property double x\r\n"
      "property double y\r\n"
      "property double z\r\n"
      "property float nx\r\n"
      "property float ny\r\n"
      "property float nz\r\n"
      "property uchar red\r\n"
      "property uchar green\r\n"
      "property uchar blue\r\n"
      "element face 2\r\n"
      "property list uchar int vertex_indices\r\n"
      "property short material\r\n"
      "element edge 1\r\n"
      "property int vertex1\r\n"
      "property int vertex2\r\n"
      "end_header\r\n";
  append<std::uint8_t>(bytes, 200);
  append<std::uint16_t>(bytes, 30);
  const double coordinates[3][3] = {{1234.5678901234, -0.1, 1e-9}, {0, 1, 2}, {-1748.25, 912.125, 3e4}};
  for (const auto& xyz : coordinates) {
    for (const double c : xyz) append(bytes, c);
    for (const float n : {0.0f, 1.0f, 0.0f}) append(bytes, n);
    for (const int colour : {10, 20, 30}) append(bytes, static_cast<std::uint8_t>(colour));
  }
  for (const std::vector<std::int32_t>& face : {std::vector<std::int32_t>{0, 1, 2}, {2, 1, 0, 1}}) {
    append(bytes, static_cast<std::uint8_t>(face.size()));
    for (const std::int32_t index : face) append(bytes, index);
    append<std::int16_t>(bytes, 0);
  }
  append<std::int32_t>(bytes, 0);
  append<std::int32_t>(bytes, 2);

  const auto cloud = parsed(bytes);
  EXPECT_EQ(cloud.heads, std::vector<std::string>{"unknown"});
  ASSERT_EQ(cloud.points.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_EQ(cloud.points[i].position[axis], static_cast<float>(coordinates[i][axis])) << i << " " << axis;
    EXPECT_EQ(cloud.points[i].normal, Eigen::Vector3f(0, 1, 0));
    EXPECT_EQ(cloud.points[i].confidence, 1.0f);
    EXPECT_EQ(cloud.points[i].head, 0);
  }
}

TEST(CloudPlyParse, EveryScalarTypeIsReadAndSkippedByItsSize) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\ncomment head 0 a\ncomment head 1 b\ncomment head 2 c\n"
      "element vertex 1\n"
      "property char c1\nproperty int8 c2\nproperty uchar c3\nproperty uint8 c4\n"
      "property short x\nproperty int16 s2\nproperty ushort s3\nproperty uint16 head\n"
      "property int y\nproperty int32 i2\nproperty uint i3\nproperty uint32 nx\n"
      "property float32 f1\nproperty float64 z\nproperty double d2\nproperty float confidence\n"
      "end_header\n";
  append<std::int8_t>(bytes, -1);
  append<std::int8_t>(bytes, -2);
  append<std::uint8_t>(bytes, 3);
  append<std::uint8_t>(bytes, 4);
  append<std::int16_t>(bytes, -300);
  append<std::int16_t>(bytes, 6);
  append<std::uint16_t>(bytes, 7);
  append<std::uint16_t>(bytes, 2);
  append<std::int32_t>(bytes, -70000);
  append<std::int32_t>(bytes, 10);
  append<std::uint32_t>(bytes, 11);
  append<std::uint32_t>(bytes, 1);
  append<float>(bytes, 13.5f);
  append<double>(bytes, 0.25);
  append<double>(bytes, 15.5);
  append<float>(bytes, 0.75f);
  const auto cloud = parsed(bytes);
  ASSERT_EQ(cloud.points.size(), 1u);
  EXPECT_EQ(cloud.points[0].position, Eigen::Vector3f(-300, -70000, 0.25f));
  EXPECT_EQ(cloud.points[0].normal, Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(cloud.points[0].confidence, 0.75f);
  EXPECT_EQ(cloud.points[0].head, 2);
}

TEST(CloudPlyParse, AbsentOptionalPropertiesTakeTheirDefaults) {
  const auto cloud = parsed(
      "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "end_header\r\n1 2 3\r\n\r\n  4\t5 6  \r\n");
  EXPECT_EQ(cloud.heads, std::vector<std::string>{"unknown"});
  ASSERT_EQ(cloud.points.size(), 2u);
  EXPECT_EQ(cloud.points[1].position, Eigen::Vector3f(4, 5, 6));
  for (const CloudPoint& p : cloud.points) {
    EXPECT_EQ(p.normal, Eigen::Vector3f::Zero());
    EXPECT_EQ(p.confidence, 1.0f);
    EXPECT_EQ(p.head, 0);
  }
}

TEST(CloudPlyParse, MessagesNameTheGivenSource) {
  const auto cloud = parseCloudPly("ply\nformat ascii 1.0\nelement vertex x\nend_header\n", "upload 7");
  EXPECT_TRUE(failsWith(cloud, ErrorCode::InvalidInput, {"upload 7:3: element 'vertex' count 'x' is not a count"}));
}

// ---- garbage -------------------------------------------------------------------------------

std::string writtenBytes(const PointCloud& cloud) {
  const test::TempFolder folder;
  const fs::path file = folder.path() / "cloud.ply";
  EXPECT_TRUE(writeCloudPly(file, cloud));
  return readFile(file).value_or(std::string());
}

TEST(CloudPlyParse, EveryStrictPrefixOfABinaryFileIsRejected) {
  const std::string bytes = writtenBytes(sampleCloud(4));
  const auto whole = parseCloudPly(bytes, "whole");
  ASSERT_TRUE(whole) << whole.error().message;
  for (std::size_t size = 0; size < bytes.size(); ++size)
    EXPECT_FALSE(parseCloudPly(std::string_view(bytes).substr(0, size), "prefix")) << size << " bytes";
}

TEST(CloudPlyParse, DamagedFilesAreRejectedOrReadWithinTheirSize) {
  const std::string ascii =
      "ply\nformat ascii 1.0\ncomment head 0 a\ncomment head 1 b\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar head\nelement face 1\nproperty list uchar int v\n"
      "end_header\n1 2 3 0\n4 5 6 1\n7 8 9 0\n3 0 1 2\n";
  std::mt19937 random(1234);
  for (const std::string& original : {writtenBytes(sampleCloud(4)), ascii}) {
    for (int trial = 0; trial < 3000; ++trial) {
      std::string damaged = original;
      const int flips = 1 + trial % 4;
      for (int k = 0; k < flips; ++k) {
        // Mostly in the header, where a flip changes the most.
        const std::size_t span = trial % 2 == 0 ? std::min<std::size_t>(damaged.size(), 200) : damaged.size();
        damaged[random() % span] = static_cast<char>(random() % 256);
      }
      const auto cloud = parseCloudPly(damaged, "damaged");
      if (cloud) {
        EXPECT_LE(cloud->points.size(), damaged.size());
      } else {
        EXPECT_EQ(cloud.error().message.rfind("damaged", 0), 0u) << cloud.error().message;
      }
    }
  }
}

// ---- the malformed sample files ------------------------------------------------------------

struct MalformedCase {
  const char* name;  // the file is tests/data/malformed/ply/NAME.ply
  ErrorCode code;
  int line;  // of the header or the ascii row named first; 0: none
  std::vector<std::string> parts;
};

class MalformedPly : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedPly, IsRejectedSayingWhereAndWhat) {
  const MalformedCase& c = GetParam();
  const fs::path file = kMalformedDir / (std::string(c.name) + ".ply");
  ASSERT_TRUE(fs::exists(file)) << file;
  const auto cloud = readCloudPly(file);
  EXPECT_TRUE(failsWith(cloud, c.code, c.parts));
  if (!cloud) {
    const std::string prefix = file.string() + (c.line > 0 ? ":" + std::to_string(c.line) : std::string()) + ": ";
    EXPECT_EQ(cloud.error().message.rfind(prefix, 0), 0u) << cloud.error().message;
  }
}

using enum ErrorCode;

INSTANTIATE_TEST_SUITE_P(
    SampleFiles, MalformedPly,
    ::testing::Values(
        MalformedCase{"truncated_binary", Corrupt, 0, {"truncated: vertex 2 of 5"}},
        MalformedCase{"bad_magic", InvalidInput, 0, {"not a PLY file: it starts with '# exported mesh', not 'ply'"}},
        MalformedCase{"big_endian", Unsupported, 2, {"format binary_big_endian is not supported"}},
        MalformedCase{"missing_end_header", InvalidInput, 0, {"missing end_header"}},
        MalformedCase{"huge_vertex_count",
                      Corrupt,
                      6,
                      {"element 'vertex' declares 4000000000 records, more than the 58 bytes after the header"}},
        MalformedCase{"ascii_garbage_row", InvalidInput, 9, {"vertex 1: 'two' is not a number (property 'y')"}},
        MalformedCase{"nan_coordinate", InvalidInput, 10, {"vertex 2: y nan is not a finite float"}},
        MalformedCase{
            "head_out_of_range", InvalidInput, 0, {"vertex 3: head 2 is out of range: the file names 2 head(s)"}},
        MalformedCase{"unsupported_version", Unsupported, 3, {"scanstation-cloud version 2 is not supported"}},
        MalformedCase{"binary_junk", InvalidInput, 0, {"not a PLY file: it starts with '\\x89PNG'"}},
        MalformedCase{"empty", InvalidInput, 0, {"not a PLY file: it is empty"}},
        MalformedCase{"unknown_format", InvalidInput, 2, {"unknown format 'binary'"}},
        MalformedCase{"ply_version", Unsupported, 2, {"PLY version '2.0' is not supported"}},
        MalformedCase{"bad_count", InvalidInput, 3, {"element 'vertex' count '-3' is not a count"}},
        MalformedCase{"vertex_list", InvalidInput, 7, {"vertex property 'weights' is a list"}},
        MalformedCase{"missing_z", InvalidInput, 4, {"the vertex element has no property 'z'"}},
        MalformedCase{"unknown_type", InvalidInput, 6, {"unknown property type 'float128'"}},
        MalformedCase{"unknown_header_line", InvalidInput, 3, {"unknown header line 'elemnt vertex 1'"}},
        MalformedCase{"property_before_element", InvalidInput, 3, {"property line before any element line"}},
        MalformedCase{"head_comment_gap", InvalidInput, 4, {"comment for head 2, expected head 1"}},
        MalformedCase{"no_vertex_element", InvalidInput, 0, {"the header declares no vertex element"}},
        MalformedCase{"short_row", InvalidInput, 9, {"vertex 1: the row ends before property 'z'"}},
        MalformedCase{"ascii_extra_value",
                      InvalidInput,
                      9,
                      {"vertex 1: more values than the header declares: '1' after property 'z'"}},
        MalformedCase{"ascii_truncated", Corrupt, 0, {"truncated: vertex 3 of 4"}},
        MalformedCase{"truncated_face", Corrupt, 0, {"truncated: face 1 of 2"}},
        MalformedCase{"trailing_bytes", Corrupt, 0, {"5 byte(s) after the last element"}},
        MalformedCase{"double_overflow", InvalidInput, 0, {"vertex 1: x 1e+300 is not a finite float"}}),
    test::CaseName());

}  // namespace
}  // namespace scanstation
