// The semantic body end to end on the MakeHuman test bodies (tests/data/bodies): slicing,
// segmentation, measurements, the woven surface and its documents -- and the inputs that must be
// refused. Each body is sliced, segmented, measured and built once and shared by the tests.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "scanstation/body/semantic_body.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/mesh/mesh_distance.hpp"
#include "scanstation/mesh/mesh_topology.hpp"
#include "scan_fixtures.hpp"

namespace scanstation::body {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3f;
constexpr float inf = std::numeric_limits<float>::infinity();

const std::array<BodyPart, bodyPartCount> allParts{BodyPart::Head,    BodyPart::Chest,    BodyPart::Torso,  BodyPart::LeftArm,
                                                    BodyPart::RightArm, BodyPart::LeftLeg, BodyPart::RightLeg};

std::string bodyDir(const std::string& name) { return std::string(SCANSTATION_SOURCE_DIR "/tests/data/bodies/") + name; }

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// One test body and everything made from it, each stage made on first use.
struct BodyCase {
  std::string name;
  TriangleMesh mesh;
  nlohmann::json info;  // body.json
  std::unique_ptr<SurfaceSections> sections;
  SliceStack stack;
  std::optional<Result<Segmentation>> segmentation;
  std::optional<Result<Measurements>> measurements;
  std::optional<Result<SemanticBody>> semantic;

  float height() const { return mesh.bounds().max.y() - mesh.bounds().min.y(); }

  const Segmentation& segmented() {
    if (!segmentation) {
      stack = sliceBody(*sections, 5);
      segmentation = segmentBody(stack, *sections);
    }
    if (!*segmentation) ADD_FAILURE() << name << ": " << segmentation->error().message;
    return segmentation->value();
  }
  const Measurements& measured() {
    if (!measurements) {
      const Segmentation& s = segmented();
      measurements = measureBody(stack, s, *sections);
    }
    if (!*measurements) ADD_FAILURE() << name << ": " << measurements->error().message;
    return measurements->value();
  }
  const SemanticBody& built() {
    if (!semantic) semantic = buildSemanticBody(*sections, BodyOptions{});
    if (!*semantic) ADD_FAILURE() << name << ": " << semantic->error().message;
    return semantic->value();
  }
};

// Loads a body (once per test binary); a failure to load is a hard test failure.
BodyCase& body(const std::string& name) {
  static std::map<std::string, std::unique_ptr<BodyCase>> cache;
  auto& entry = cache[name];
  if (!entry) {
    auto created = std::make_unique<BodyCase>();
    created->name = name;
    auto mesh = readObj(bodyDir(name) + "/body.obj");
    if (!mesh) throw std::runtime_error(mesh.error().message);
    created->mesh = std::move(*mesh);
    created->info = nlohmann::json::parse(readText(bodyDir(name) + "/body.json"));
    auto sections = meshSections(created->mesh);
    if (!sections) throw std::runtime_error(sections.error().message);
    created->sections = std::move(*sections);
    entry = std::move(created);
  }
  return *entry;
}

// The mesh's vertices as an oriented cloud (the normals from the mesh), moved by `offset`,
// keeping those with `keep`.
template <typename Keep>
PointCloud vertexCloud(const TriangleMesh& mesh, const Vector3f& offset, Keep keep) {
  const std::vector<Vector3f> normals = mesh.vertexNormals();
  PointCloud cloud;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!keep(mesh.vertices[i])) continue;
    CloudPoint p;
    p.position = mesh.vertices[i] + offset;
    p.normal = normals[i];
    p.confidence = 1;
    cloud.points.push_back(p);
  }
  return cloud;
}

// Section options for a cloud of a mesh's vertices, about 12 mm apart: the slab and kernel widened
// to match (the defaults suit a scan's ~2 mm), and coarse sections, so that it is quick to slice.
CloudSectionOptions sparseCloud() {
  CloudSectionOptions options;
  options.cellMm = 3;
  options.slabMm = 10;
  options.kernelMm = 15;
  return options;
}

// Points sampled on the mesh's triangles, `density` per mm^2 (deterministically), with the
// normals interpolated from the vertices': a dense cloud as a scan would give, without gaps.
PointCloud sampledCloud(const TriangleMesh& mesh, float density, const Vector3f& offset = {0, 0, 0}) {
  const std::vector<Vector3f> normals = mesh.vertexNormals();
  PointCloud cloud;
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return float((state >> 40) & 0xffffff) / float(1 << 24);
  };
  double carry = 0;
  for (const auto& t : mesh.triangles) {
    const Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    carry += 0.5 * double((b - a).cross(c - a).norm()) * double(density);
    for (; carry >= 1; carry -= 1) {
      float u = uniform(), v = uniform();
      if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
      }
      CloudPoint p;
      p.position = a + u * (b - a) + v * (c - a) + offset;
      p.normal = ((1 - u - v) * normals[t[0]] + u * normals[t[1]] + v * normals[t[2]]).normalized();
      p.confidence = 1;
      cloud.points.push_back(p);
    }
  }
  return cloud;
}

// A closed box [x0, x1] x [y0, y1] x [z0, z1], counter-clockwise seen from outside.
TriangleMesh box(const Vector3f& lo, const Vector3f& hi) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  mesh.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return mesh;
}

class Body : public ::testing::TestWithParam<std::string> {
 protected:
  BodyCase& b() { return body(GetParam()); }
};

INSTANTIATE_TEST_SUITE_P(MakeHuman, Body, ::testing::Values("mh_male_average", "mh_female_average", "mh_male_heavy_older"),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });

// ---- slicing and segmentation ----------------------------------------------------------------

TEST_P(Body, StackIsEvenlySpacedAndLinksAreInRange) {
  BodyCase& c = b();
  (void)c.segmented();
  const SliceStack& stack = c.stack;
  EXPECT_EQ(stack.spacing, 5);
  ASSERT_GT(stack.slices.size(), 300u);
  EXPECT_NEAR(stack.slices.front().y, c.mesh.bounds().min.y() + 2.5f, 1e-3);
  EXPECT_LT(stack.slices.back().y, c.mesh.bounds().max.y());
  EXPECT_GT(stack.slices.back().y, c.mesh.bounds().max.y() - 5.01f);
  for (std::size_t k = 0; k + 1 < stack.slices.size(); ++k) EXPECT_NEAR(stack.slices[k + 1].y - stack.slices[k].y, 5, 1e-3);
  ASSERT_EQ(stack.links.size(), stack.slices.size() - 1);
  for (std::size_t k = 0; k < stack.links.size(); ++k)
    for (const SliceLink& link : stack.links[k]) {
      ASSERT_LT(link.lower, stack.slices[k].contours.size());
      ASSERT_LT(link.upper, stack.slices[k + 1].contours.size());
    }
  for (const Slice& slice : stack.slices)
    for (const Contour& contour : slice.contours) {
      EXPECT_GT(signedArea(contour.points), 0);
      EXPECT_FALSE(contour.anyBridged()) << "a mesh's sections are exact";
    }
}

TEST_P(Body, StatureIsTheMeshHeight) {
  BodyCase& c = b();
  const Segmentation& s = c.segmented();
  EXPECT_NEAR(s.stature(), c.height(), 1.0f);
  EXPECT_NEAR(s.stature(), c.info["stature_mm"].get<float>(), 1.0f);
  EXPECT_FLOAT_EQ(s.floorY, c.mesh.bounds().min.y());
}

TEST_P(Body, KeyLevelsAreInTheirBands) {
  const Segmentation& s = b().segmented();
  const float H = s.stature();
  auto rel = [&](float y) { return (y - s.floorY) / H; };
  EXPECT_GE(rel(s.crotchY), 0.44f);
  EXPECT_LE(rel(s.crotchY), 0.52f);
  for (Side side : {Left, Right}) {
    EXPECT_GE(rel(s.armpitY[side]), 0.70f) << "side " << side;
    EXPECT_LE(rel(s.armpitY[side]), 0.80f) << "side " << side;
  }
  EXPECT_GE(rel(s.neckY), 6.7f / 8);
  EXPECT_LE(rel(s.neckY), 7.2f / 8);
  EXPECT_FLOAT_EQ(s.chestY, std::max(s.armpitY[Left], s.armpitY[Right]));
  EXPECT_LT(s.chestY, s.neckY);
  // The bodies are symmetric: both armpits within a section or two of each other.
  EXPECT_NEAR(s.armpitY[Left], s.armpitY[Right], 10.0f);
}

TEST_P(Body, CrotchMatchesTheBodyFile) {
  BodyCase& c = b();
  const Segmentation& s = c.segmented();
  // body.json's crotch height is approximate (found on its own slicing).
  EXPECT_NEAR(s.crotchY, c.info["reference_girths"]["crotch_height_mm_approx"].get<float>(), 15.0f);
}

TEST_P(Body, PartsAreOnTheirSides) {
  BodyCase& c = b();
  const Segmentation& s = c.segmented();
  ASSERT_EQ(s.parts.size(), c.stack.slices.size());
  std::set<BodyPart> seen;
  for (std::size_t k = 0; k < c.stack.slices.size(); ++k) {
    ASSERT_EQ(s.parts[k].size(), c.stack.slices[k].contours.size());
    const float y = c.stack.slices[k].y;
    for (std::size_t i = 0; i < s.parts[k].size(); ++i) {
      const BodyPart part = s.parts[k][i];
      seen.insert(part);
      const float x = areaCentroid(c.stack.slices[k].contours[i].points).y();  // v is world x
      SCOPED_TRACE(::testing::Message() << partName(part) << " contour " << i << " at y " << y);
      switch (part) {
        case BodyPart::LeftArm: EXPECT_GT(x, 0); break;
        case BodyPart::RightArm: EXPECT_LT(x, 0); break;
        case BodyPart::LeftLeg:
          EXPECT_GT(x, 0);
          EXPECT_LT(y, s.crotchY + 5);
          break;
        case BodyPart::RightLeg:
          EXPECT_LT(x, 0);
          EXPECT_LT(y, s.crotchY + 5);
          break;
        case BodyPart::Head: EXPECT_GE(y, s.neckY); break;
        case BodyPart::Chest:
          EXPECT_GE(y, s.chestY);
          EXPECT_LT(y, s.neckY);
          break;
        case BodyPart::Torso: EXPECT_LT(y, s.chestY); break;
      }
    }
  }
  for (BodyPart p : allParts) EXPECT_TRUE(seen.contains(p)) << partName(p) << " never labelled";
}

TEST_P(Body, ChainsRunWhereTheirPartsAre) {
  BodyCase& c = b();
  const Segmentation& s = c.segmented();
  ASSERT_FALSE(s.trunk.empty());
  EXPECT_LE(c.stack.slices[s.trunk.front().slice].y, s.crotchY + 5);
  EXPECT_GE(c.stack.slices[s.trunk.back().slice].y, s.neckY);
  EXPECT_NEAR(s.crownY, c.mesh.bounds().max.y(), 1.0f);
  for (std::size_t i = 0; i + 1 < s.trunk.size(); ++i) EXPECT_EQ(s.trunk[i + 1].slice, s.trunk[i].slice + 1);
  for (Side side : {Left, Right}) {
    ASSERT_FALSE(s.legs[side].empty());
    ASSERT_FALSE(s.arms[side].empty());
    // The soles' first section (heels and balls apart) is dropped as short branches; the next is a foot.
    EXPECT_LT(c.stack.slices[s.legs[side].front().slice].y, s.floorY + 10) << "the legs reach the floor";
    for (const ContourRef& r : s.legs[side]) EXPECT_EQ(s.partOf(r), side == Left ? BodyPart::LeftLeg : BodyPart::RightLeg);
    for (const ContourRef& r : s.arms[side]) EXPECT_EQ(s.partOf(r), side == Left ? BodyPart::LeftArm : BodyPart::RightArm);
    // The arm's chain ends at the armpit.
    EXPECT_NEAR(c.stack.slices[s.arms[side].back().slice].y + 2.5f, s.armpitY[side], 0.01f);
    // In the A-pose the hands hang far below the armpits.
    EXPECT_LT(c.stack.slices[s.arms[side].front().slice].y, s.armpitY[side] - 0.15f * s.stature());
  }
}

// ---- inputs that are not a standing person ---------------------------------------------------

TEST(SegmentBody, BoxHasNoLegs) {
  auto surface = meshSections(box({-200, 0, -150}, {200, 1700, 150}));
  ASSERT_TRUE(surface) << surface.error().message;
  const SliceStack stack = sliceBody(**surface, 5);
  ASSERT_FALSE(stack.slices.empty());
  auto s = segmentBody(stack, **surface);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(s.error().message.find("legs"), std::string::npos) << s.error().message;
}

TEST(SegmentBody, TooShortIsRefused) {
  auto surface = meshSections(box({-200, 0, -150}, {200, 500, 150}));
  ASSERT_TRUE(surface) << surface.error().message;
  auto s = segmentBody(sliceBody(**surface, 5), **surface);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("tall"), std::string::npos) << s.error().message;
}

TEST(SegmentBody, DenseCloudLiftedOffTheFloorDoesNotReachIt) {
  // The same cloud on the floor segments (CloudBody.DenseCloudSegmentsAndMeasuresLikeTheMesh).
  const TriangleMesh& mesh = body("mh_female_average").mesh;
  auto surface = cloudSections(sampledCloud(mesh, 0.1f, {0, 500, 0}));
  ASSERT_TRUE(surface) << surface.error().message;
  auto s = segmentBody(sliceBody(**surface, 10), **surface);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("does not reach the floor"), std::string::npos) << s.error().message;
}

TEST(SegmentBody, DenseCloudOffThePlatformsCentreIsRefused) {
  // The same cloud on the platform's axis segments (CloudBody.DenseCloudSegmentsAndMeasuresLikeTheMesh).
  const TriangleMesh& mesh = body("mh_female_average").mesh;
  auto surface = cloudSections(sampledCloud(mesh, 0.1f, {320, 0, 0}));
  ASSERT_TRUE(surface) << surface.error().message;
  auto s = segmentBody(sliceBody(**surface, 10), **surface);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("from the platform's centre"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("320"), std::string::npos) << s.error().message;
}

TEST(SegmentBody, CloudAboveTheFloorDoesNotReachIt) {
  const TriangleMesh& mesh = body("mh_male_average").mesh;
  auto surface = cloudSections(vertexCloud(mesh, {0, 500, 0}, [](const Vector3f&) { return true; }), sparseCloud());
  ASSERT_TRUE(surface) << surface.error().message;
  auto s = segmentBody(sliceBody(**surface, 20), **surface);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::InvalidInput);
  EXPECT_NE(s.error().message.find("does not reach the floor"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("50"), std::string::npos) << "says how far above: " << s.error().message;
}

TEST(SegmentBody, UpperHalfOfABodyDoesNotReachTheFloor) {
  const TriangleMesh& mesh = body("mh_female_average").mesh;
  auto surface = cloudSections(vertexCloud(mesh, {0, 0, 0}, [](const Vector3f& v) { return v.y() > 900; }), sparseCloud());
  ASSERT_TRUE(surface) << surface.error().message;
  auto s = segmentBody(sliceBody(**surface, 20), **surface);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("does not reach the floor"), std::string::npos) << s.error().message;
}

TEST(SegmentBody, EmptyStackIsRefused) {
  auto surface = meshSections(box({-200, 0, -150}, {200, 1700, 150}));
  ASSERT_TRUE(surface) << surface.error().message;
  auto s = segmentBody(SliceStack{}, **surface);
  ASSERT_FALSE(s);
  EXPECT_FALSE(s.error().message.empty());
}

TEST(SegmentBody, SemanticBodyOfABoxFailsWithTheSegmentationsReason) {
  auto surface = meshSections(box({-200, 0, -150}, {200, 1700, 150}));
  ASSERT_TRUE(surface) << surface.error().message;
  auto built = buildSemanticBody(**surface, BodyOptions{});
  ASSERT_FALSE(built);
  EXPECT_NE(built.error().message.find("legs"), std::string::npos) << built.error().message;
}

// One body only: a cloud's sections cost much more than a mesh's (and ten times that under ASan).
TEST(CloudBody, DenseCloudSegmentsAndMeasuresLikeTheMesh) {
  BodyCase& c = body("mh_female_average");
  const Segmentation& fromMesh = c.segmented();
  const Measurements& meshGirths = c.measured();
  auto surface = cloudSections(sampledCloud(c.mesh, 0.1f));  // about 3 mm apart
  ASSERT_TRUE(surface) << surface.error().message;
  EXPECT_TRUE((*surface)->measured());
  const SliceStack stack = sliceBody(**surface, 5);
  auto s = segmentBody(stack, **surface);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_NEAR(s->stature(), fromMesh.stature(), 2.0f);
  EXPECT_NEAR(s->crotchY, fromMesh.crotchY, 10.0f);
  EXPECT_NEAR(s->armpitY[Left], fromMesh.armpitY[Left], 10.0f);
  EXPECT_NEAR(s->armpitY[Right], fromMesh.armpitY[Right], 10.0f);
  EXPECT_NEAR(s->neckY, fromMesh.neckY, 10.0f);
  auto m = measureBody(stack, *s, **surface);
  ASSERT_TRUE(m) << m.error().message;
  for (const Girth& g : meshGirths.girths) {
    // The wrists are left out: where they are taken is not yet stable (WristIsNotAboveANarrowerSectionOfTheArm).
    if (g.name.ends_with("_wrist")) continue;
    const Girth* fromCloud = m->girth(g.name);
    ASSERT_NE(fromCloud, nullptr) << g.name;
    EXPECT_NEAR(fromCloud->value, g.value, std::max(2.0f, 0.015f * g.value)) << g.name;
    EXPECT_LT(fromCloud->bridged, 0.05f) << g.name << ": a dense cloud has no gaps to bridge";
  }
}

// ---- measurements ----------------------------------------------------------------------------

TEST_P(Body, EveryGirthIsRemeasuredInItsOwnPlane) {
  BodyCase& c = b();
  const Measurements& m = c.measured();
  ASSERT_FALSE(m.girths.empty());
  for (const Girth& g : m.girths) {
    SCOPED_TRACE(g.name);
    EXPECT_NEAR(g.normal.norm(), 1, 1e-4);
    const float reach = g.normal.y() > 0.999f ? inf : 160;
    const PlaneGirth again = girthInPlane(*c.sections, SectionPlane::through(g.point, g.normal), reach);
    ASSERT_TRUE(again.found) << "no section contains the girth's point";
    EXPECT_NEAR(again.tape, g.value, 0.5f);
    EXPECT_NEAR(again.contour, g.contourLength, 0.5f);
    EXPECT_EQ(g.bridged, 0) << "a mesh has no gaps";
  }
}

TEST_P(Body, NamedGirthsLengthsAndLandmarksArePresent) {
  const Measurements& m = b().measured();
  for (const char* name : {"neck", "chest", "waist", "hip", "left_thigh", "right_thigh", "left_upper_arm", "right_upper_arm",
                           "left_wrist", "right_wrist", "left_ankle", "right_ankle"})
    EXPECT_NE(m.girth(name), nullptr) << name;
  for (const char* name : {"inseam", "shoulder_width", "left_arm_length", "right_arm_length"})
    EXPECT_NE(m.length(name), nullptr) << name;
  for (const char* name : {"crotch", "left_nipple", "right_nipple", "left_scapula", "right_scapula", "neck", "waist"})
    EXPECT_NE(m.landmark(name), nullptr) << name;
  EXPECT_EQ(m.girth("knee_of_the_bee"), nullptr);
}

TEST_P(Body, GirthsHaveTheirPartsAndPlanes) {
  const Measurements& m = b().measured();
  struct Expect {
    const char* name;
    BodyPart part;
    bool horizontal;
  };
  for (const Expect& e : {Expect{"neck", BodyPart::Head, true}, Expect{"chest", BodyPart::Torso, true},
                          Expect{"waist", BodyPart::Torso, true}, Expect{"hip", BodyPart::Torso, true},
                          Expect{"left_thigh", BodyPart::LeftLeg, false}, Expect{"right_ankle", BodyPart::RightLeg, false},
                          Expect{"left_upper_arm", BodyPart::LeftArm, false}, Expect{"right_wrist", BodyPart::RightArm, false}}) {
    const Girth* g = m.girth(e.name);
    ASSERT_NE(g, nullptr) << e.name;
    EXPECT_EQ(g->part, e.part) << e.name;
    if (e.horizontal) {
      EXPECT_GT(g->normal.y(), 0.999f) << e.name;
    }
  }
  // The arms hang out in the A-pose: their planes are well off horizontal.
  EXPECT_LT(m.girth("left_upper_arm")->normal.y(), 0.99f);
  EXPECT_GT(m.girth("left_upper_arm")->point.x(), 0);
  EXPECT_LT(m.girth("right_upper_arm")->point.x(), 0);
  EXPECT_GT(m.girth("left_thigh")->point.x(), 0);
  EXPECT_LT(m.girth("right_thigh")->point.x(), 0);
}

TEST_P(Body, GirthsAreInProportion) {
  BodyCase& c = b();
  const Measurements& m = c.measured();
  const float waist = m.girth("waist")->value, hip = m.girth("hip")->value, chest = m.girth("chest")->value;
  EXPECT_LT(waist, hip);
  EXPECT_LT(waist, chest);
  EXPECT_LT(m.girth("neck")->value, waist);
  EXPECT_LT(m.girth("left_wrist")->value, m.girth("left_upper_arm")->value);
  EXPECT_LT(m.girth("left_ankle")->value, m.girth("left_thigh")->value);
  EXPECT_FLOAT_EQ(m.stature, c.segmented().stature());
  // The body file's reference girths are hull perimeters of horizontal sections in similar bands.
  const auto& ref = c.info["reference_girths"];
  EXPECT_NEAR(waist, ref["waist_min_0.56-0.68H"]["girth_mm"].get<float>(), 0.05f * waist);
  EXPECT_NEAR(hip, ref["hip_max_crotch-0.56H"]["girth_mm"].get<float>(), 0.05f * hip);
}

TEST_P(Body, LeftAndRightGirthsAgree) {
  const Measurements& m = b().measured();
  for (const char* limb : {"thigh", "upper_arm", "wrist", "ankle"}) {
    const Girth* l = m.girth(std::string("left_") + limb);
    const Girth* r = m.girth(std::string("right_") + limb);
    ASSERT_TRUE(l && r) << limb;
    EXPECT_NEAR(l->value, r->value, 3.0f) << limb;
  }
}

// The wrist girth is the narrowest section between the hand and the forearm: going up the arm from
// it (along its plane's normal, which points up the limb), no section is markedly thinner.
TEST_P(Body, WristIsNotAboveANarrowerSectionOfTheArm) {
  BodyCase& c = b();
  const Measurements& m = c.measured();
  for (const char* name : {"left_wrist", "right_wrist"}) {
    const Girth* wrist = m.girth(name);
    ASSERT_NE(wrist, nullptr) << name;
    ASSERT_GT(wrist->normal.y(), 0) << name;
    float narrowest = inf, at = 0;
    for (float s = 10; s <= 120; s += 10) {
      const PlaneGirth g = girthInPlane(*c.sections, SectionPlane::through(wrist->point + s * wrist->normal, wrist->normal), 160);
      if (g.found && g.tape < narrowest) {
        narrowest = g.tape;
        at = s;
      }
    }
    ASSERT_TRUE(std::isfinite(narrowest)) << name << ": no section up the arm";
    EXPECT_GE(narrowest, 0.97f * wrist->value) << name << " is " << wrist->value << " mm but " << at
                                                << " mm further up the arm the section is " << narrowest << " mm";
  }
}

// The ankle girth is the narrowest section of the leg above the foot: no horizontal section of the
// leg between 0.045 H and 0.1 H (where it is searched) is markedly thinner.
TEST_P(Body, AnkleIsTheNarrowestSectionAboveTheFoot) {
  BodyCase& c = b();
  const Measurements& m = c.measured();
  const Segmentation& s = c.segmented();
  const float H = s.stature();
  for (Side side : {Left, Right}) {
    const char* name = side == Left ? "left_ankle" : "right_ankle";
    const Girth* ankle = m.girth(name);
    ASSERT_NE(ankle, nullptr) << name;
    float narrowest = inf, at = 0;
    for (const ContourRef& r : s.legs[side]) {
      const float y = c.stack.slices[r.slice].y;
      if (y < s.floorY + 0.045f * H || y > s.floorY + 0.1f * H) continue;
      const float tape = tapeLength(c.stack.slices[r.slice].contours[r.contour].points);
      if (tape < narrowest) {
        narrowest = tape;
        at = y;
      }
    }
    ASSERT_TRUE(std::isfinite(narrowest)) << name;
    EXPECT_LE(ankle->value, 1.02f * narrowest + 1) << name << " is " << ankle->value << " mm at y " << ankle->point.y()
                                                   << " but the leg's horizontal section at y " << at << " is " << narrowest << " mm";
  }
}

TEST_P(Body, TapeIsNeverLongerThanTheContour) {
  const Measurements& m = b().measured();
  for (const Girth& g : m.girths) {
    EXPECT_GE(g.contourLength, g.value - 0.1f) << g.name;
    EXPECT_GT(g.value, 50) << g.name;
  }
}

TEST_P(Body, LengthsAreConsistent) {
  BodyCase& c = b();
  const Measurements& m = c.measured();
  const Segmentation& s = c.segmented();
  ASSERT_NE(m.length("inseam"), nullptr);
  EXPECT_NEAR(m.length("inseam")->value, s.crotchY - s.floorY, 0.01f);
  const Length* shoulders = m.length("shoulder_width");
  ASSERT_NE(shoulders, nullptr);
  ASSERT_EQ(shoulders->path.size(), 2u);
  EXPECT_NEAR(shoulders->value, (shoulders->path[0] - shoulders->path[1]).norm(), 0.01f);
  EXPECT_GT(shoulders->path[0].x(), 0) << "the left shoulder first, on +X";
  EXPECT_GT(shoulders->value, 0.15f * s.stature());
  EXPECT_LT(shoulders->value, 0.35f * s.stature());
  for (const char* name : {"left_arm_length", "right_arm_length"}) {
    const Length* arm = m.length(name);
    ASSERT_NE(arm, nullptr) << name;
    ASSERT_GE(arm->path.size(), 2u) << name;
    float along = 0;
    for (std::size_t i = 0; i + 1 < arm->path.size(); ++i) along += (arm->path[i + 1] - arm->path[i]).norm();
    EXPECT_NEAR(arm->value, along, 0.05f) << name << ": the length is its path's";
    EXPECT_GT(arm->value, 0.25f * s.stature()) << name;
    EXPECT_LT(arm->value, 0.45f * s.stature()) << name;
  }
  EXPECT_NEAR(m.length("left_arm_length")->value, m.length("right_arm_length")->value, 10.0f);
}

TEST_P(Body, LandmarksAreWhereTheyBelong) {
  BodyCase& c = b();
  const Measurements& m = c.measured();
  const Segmentation& s = c.segmented();
  const Landmark* crotch = m.landmark("crotch");
  const Landmark* neck = m.landmark("neck");
  ASSERT_TRUE(crotch && neck);
  EXPECT_NEAR(crotch->position.y(), s.crotchY, 0.01f);
  EXPECT_NEAR(crotch->position.x(), 0, 20.0f) << "between the legs";
  EXPECT_NEAR(neck->position.y(), s.neckY, 0.01f);
  for (Side side : {Left, Right}) {
    const std::string name = side == Left ? "left" : "right";
    const Landmark* nipple = m.landmark(name + "_nipple");
    const Landmark* scapula = m.landmark(name + "_scapula");
    ASSERT_TRUE(nipple && scapula) << name;
    EXPECT_GT(nipple->position.z(), 0) << name << " nipple is on the front";
    EXPECT_LT(scapula->position.z(), nipple->position.z() - 100) << name << " scapula is on the back";
    EXPECT_LT(scapula->position.z(), 0) << name;
    const float sign = side == Left ? 1.0f : -1.0f;
    EXPECT_GT(sign * nipple->position.x(), 20) << name;
    EXPECT_GT(sign * scapula->position.x(), 20) << name;
    EXPECT_GT(nipple->position.y(), s.crotchY);
    EXPECT_LT(nipple->position.y(), s.chestY);
  }
}

// ---- the woven surface and the documents -----------------------------------------------------

TEST_P(Body, SurfaceIsClosedAndInOnePiece) {
  const SemanticBody& sb = b().built();
  const MeshTopologyReport report = analyseTopology(sb.surface.mesh);
  EXPECT_EQ(report.boundaryEdges, 0u) << report.describe();
  EXPECT_EQ(report.components, 1u) << report.describe();
  EXPECT_TRUE(sb.surface.mesh.validate());
  EXPECT_GT(enclosedVolume(sb.surface.mesh), 0) << "oriented outward";
}

// body_surface.hpp: "a closed, oriented 2-manifold by construction".
TEST_P(Body, SurfaceHasNoNonManifoldEdgesOrVertices) {
  const SemanticBody& sb = b().built();
  const MeshTopologyReport report = analyseTopology(sb.surface.mesh);
  EXPECT_EQ(report.nonManifoldEdges, 0u) << report.describe();
  EXPECT_EQ(report.nonManifoldVertices, 0u) << report.describe();
  EXPECT_EQ(report.inconsistentEdges, 0u) << report.describe();
}

TEST_P(Body, SurfaceHasNoDegenerateFaces) {
  const SemanticBody& sb = b().built();
  const MeshTopologyReport report = analyseTopology(sb.surface.mesh);
  EXPECT_EQ(report.degenerateFaces, 0u) << report.describe();
}

TEST_P(Body, EveryFaceHasAPartAndEveryPartHasFaces) {
  const BodySurface& surface = b().built().surface;
  ASSERT_EQ(surface.faceParts.size(), surface.mesh.triangles.size());
  ASSERT_EQ(surface.vertexParts.size(), surface.mesh.vertices.size());
  std::array<std::size_t, bodyPartCount> faces{};
  for (BodyPart p : surface.faceParts) {
    ASSERT_LT(std::size_t(p), bodyPartCount);
    ++faces[std::size_t(p)];
  }
  for (BodyPart p : allParts) EXPECT_GT(faces[std::size_t(p)], 0u) << partName(p);
}

TEST_P(Body, SurfaceFollowsTheSourceMesh) {
  BodyCase& c = b();
  const SemanticBody& sb = c.built();
  auto query = MeshDistanceQuery::create(sb.surface.mesh);
  ASSERT_TRUE(query) << query.error().message;
  // Of all the source's vertices (87-88 % today: the face's, hands' and toes' detail between
  // sections is what misses), and of those on its outer surface (93-94 %).
  EXPECT_GE(test::fractionWithin(c.mesh, *query, 2.0f), 0.865);
  const auto scene = SynthScene::create(c.mesh, 700).value();
  const std::vector<std::uint8_t> outer = test::exposedVertices(c.mesh, scene);
  EXPECT_GE(test::fractionWithin(c.mesh, *query, 2.0f, &outer), 0.93);
  // And the other way round: the surface's vertices lie on the source (they are section points).
  auto source = MeshDistanceQuery::create(c.mesh);
  ASSERT_TRUE(source) << source.error().message;
  for (std::size_t i = 0; i < sb.surface.mesh.vertices.size(); i += 7)
    ASSERT_LT(source->distance(sb.surface.mesh.vertices[i]), 0.05f) << "vertex " << i;
}

TEST_P(Body, SemanticBodyAgreesWithTheStepsDoneOneByOne) {
  BodyCase& c = b();
  const SemanticBody& sb = c.built();
  const Measurements& m = c.measured();
  EXPECT_EQ(sb.stack.slices.size(), c.stack.slices.size());
  EXPECT_FLOAT_EQ(sb.segmentation.crotchY, c.segmented().crotchY);
  ASSERT_EQ(sb.measurements.girths.size(), m.girths.size());
  for (std::size_t i = 0; i < m.girths.size(); ++i) EXPECT_FLOAT_EQ(sb.measurements.girths[i].value, m.girths[i].value);
  auto surface = buildBodySurface(c.stack, c.segmented(), LevelOfDetail{});
  ASSERT_TRUE(surface) << surface.error().message;
  EXPECT_EQ(surface->mesh.triangles.size(), sb.surface.mesh.triangles.size());
  EXPECT_GE(sb.times.totalMs, 0);
}

TEST_P(Body, CoarserLevelOfDetailGivesFewerTrianglesStillClosed) {
  BodyCase& c = b();
  LevelOfDetail lod;
  lod.maxDeviationMm = 3;
  for (PartSampling& p : lod.parts) p.sectorDegrees = std::max(p.sectorDegrees, 30.0f);
  const Segmentation& s = c.segmented();
  auto coarse = buildBodySurface(c.stack, s, lod);
  ASSERT_TRUE(coarse) << coarse.error().message;
  EXPECT_LT(coarse->mesh.triangles.size(), c.built().surface.mesh.triangles.size());
  const MeshTopologyReport report = analyseTopology(coarse->mesh);
  EXPECT_EQ(report.boundaryEdges, 0u) << report.describe();
  EXPECT_EQ(report.components, 1u) << report.describe();
}

TEST_P(Body, MeasurementsJsonHasTheDocumentedShape) {
  BodyCase& c = b();
  const SemanticBody& sb = c.built();
  const std::string text = measurementsToJson(sb.measurements);
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  ASSERT_FALSE(doc.is_discarded()) << "not JSON";
  EXPECT_EQ(doc.at("format"), "scanstation-measurements");
  EXPECT_EQ(doc.at("version"), 1);
  EXPECT_EQ(doc.at("units"), "mm");
  EXPECT_NEAR(doc.at("stature").at("value").get<double>(), sb.measurements.stature, 0.06);
  const auto& waist = doc.at("girths").at("waist");
  EXPECT_NEAR(waist.at("value").get<double>(), sb.measurements.girth("waist")->value, 0.06);
  EXPECT_NEAR(waist.at("contour_length").get<double>(), sb.measurements.girth("waist")->contourLength, 0.06);
  EXPECT_EQ(waist.at("part"), "torso");
  ASSERT_TRUE(waist.at("plane").at("point").is_array());
  ASSERT_EQ(waist.at("plane").at("point").size(), 3u);
  for (const auto& v : waist.at("plane").at("point")) EXPECT_TRUE(v.is_number());
  EXPECT_NEAR(waist.at("plane").at("point")[1].get<double>(), sb.measurements.girth("waist")->point.y(), 0.06);
  ASSERT_EQ(waist.at("plane").at("normal").size(), 3u);
  EXPECT_NEAR(waist.at("plane").at("normal")[1].get<double>(), 1.0, 1e-6);
  EXPECT_EQ(doc.at("girths").size(), sb.measurements.girths.size());
  EXPECT_NEAR(doc.at("lengths").at("inseam").at("value").get<double>(), sb.measurements.length("inseam")->value, 0.06);
  const auto& crotch = doc.at("landmarks").at("crotch");
  ASSERT_TRUE(crotch.is_array());
  ASSERT_EQ(crotch.size(), 3u);
  for (const auto& v : crotch) EXPECT_TRUE(v.is_number());
  EXPECT_NEAR(crotch[1].get<double>(), sb.segmentation.crotchY, 0.06);
}

struct PlyHeader {
  std::size_t vertices = 0, faces = 0, bytes = 0;
  bool ok = false;
};

PlyHeader readPlyHeader(const std::string& ply) {
  PlyHeader h;
  const std::size_t end = ply.find("end_header\n");
  if (end == std::string::npos) return h;
  h.bytes = end + std::strlen("end_header\n");
  std::istringstream lines(ply.substr(0, end));
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string a, b;
    std::size_t n = 0;
    words >> a >> b >> n;
    if (a == "element" && b == "vertex") h.vertices = n;
    if (a == "element" && b == "face") h.faces = n;
  }
  h.ok = true;
  return h;
}

TEST_P(Body, PlyIsBinaryAndSizedByItsHeader) {
  const SemanticBody& sb = b().built();
  const std::string ply = bodyToPly(sb.surface);
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  const PlyHeader h = readPlyHeader(ply);
  ASSERT_TRUE(h.ok);
  EXPECT_EQ(h.vertices, sb.surface.mesh.vertices.size());
  EXPECT_EQ(h.faces, sb.surface.mesh.triangles.size());
  // float x, y, z per vertex; uchar 3, uint index x 3, uchar part per face.
  EXPECT_EQ(ply.size(), h.bytes + 12 * h.vertices + 14 * h.faces);
  // The first face as written.
  ASSERT_GT(h.faces, 0u);
  const char* face = ply.data() + h.bytes + 12 * h.vertices;
  EXPECT_EQ(std::uint8_t(face[0]), 3);
  std::uint32_t first[3];
  std::memcpy(first, face + 1, 12);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(first[k], sb.surface.mesh.triangles[0][std::size_t(k)]);
  EXPECT_EQ(std::uint8_t(face[13]), std::uint8_t(sb.surface.faceParts[0]));
}

class WriteSemanticBody : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() / ("scanstation-body-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(WriteSemanticBody, WritesTheThreeFilesAndRefusesAnExistingFolder) {
  const SemanticBody& sb = body("mh_male_average").built();
  const fs::path dir = root_ / "body";
  const Status written = writeSemanticBody(sb, dir);
  ASSERT_TRUE(written) << written.error().message;
  for (const char* file : {"body.ply", "semantic.json", "measurements.json"}) EXPECT_TRUE(fs::is_regular_file(dir / file)) << file;
  EXPECT_EQ(readText(dir / "body.ply"), bodyToPly(sb.surface));
  EXPECT_EQ(readText(dir / "measurements.json"), measurementsToJson(sb.measurements));
  const nlohmann::json semantic = nlohmann::json::parse(readText(dir / "semantic.json"), nullptr, false);
  ASSERT_FALSE(semantic.is_discarded());
  EXPECT_EQ(semantic.at("format"), "scanstation-semantic-body");
  EXPECT_EQ(semantic.at("parts").size(), bodyPartCount);
  EXPECT_EQ(semantic.at("mesh").at("triangles"), sb.surface.mesh.triangles.size());
  // Nothing else left behind in the parent (no staging folder).
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(root_)) ++entries;
  EXPECT_EQ(entries, 1u);

  const Status again = writeSemanticBody(sb, dir);
  EXPECT_FALSE(again) << "an existing folder must not be overwritten";
  EXPECT_EQ(readText(dir / "body.ply"), bodyToPly(sb.surface)) << "the existing folder is untouched";
}

TEST(BuildSemanticBody, InvalidLevelOfDetailIsRefused) {
  BodyOptions options;
  options.lod.sliceSpacingMm = 0;
  auto built = buildSemanticBody(*body("mh_male_average").sections, options);
  ASSERT_FALSE(built);
  EXPECT_NE(built.error().message.find("spacing"), std::string::npos) << built.error().message;
}

}  // namespace
}  // namespace scanstation::body
