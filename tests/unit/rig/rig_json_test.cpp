#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "scanstation/rig/rig_json.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation {
namespace {

using nlohmann::json;

RigDefinition shippedRig(const std::string& file) {
  auto rig = loadRigToml(std::string(SCANSTATION_SOURCE_DIR) + "/config/rigs/" + file);
  EXPECT_TRUE(rig) << rig.error().message;
  return rig ? *rig : RigDefinition{};
}

void expectSameModel(const CameraModel& a, const CameraModel& b, const std::string& where) {
  EXPECT_EQ(a.width, b.width) << where;
  EXPECT_EQ(a.height, b.height) << where;
  EXPECT_EQ(a.fx, b.fx) << where;
  EXPECT_EQ(a.fy, b.fy) << where;
  EXPECT_EQ(a.cx, b.cx) << where;
  EXPECT_EQ(a.cy, b.cy) << where;
  EXPECT_EQ(a.distortion, b.distortion) << where;
}

void expectSamePose(const Pose& a, const Pose& b, const std::string& where) {
  EXPECT_LE((a.rotation - b.rotation).cwiseAbs().maxCoeff(), 1e-12) << where;
  EXPECT_LE((a.translation - b.translation).cwiseAbs().maxCoeff(), 1e-12) << where;
}

void expectSameRig(const RigDefinition& a, const RigDefinition& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.volume.radiusMm, b.volume.radiusMm);
  EXPECT_EQ(a.volume.heightMm, b.volume.heightMm);
  EXPECT_EQ(a.patterns.grayBits, b.patterns.grayBits);
  EXPECT_EQ(a.patterns.phaseSteps, b.patterns.phaseSteps);
  EXPECT_EQ(a.patterns.phasePeriodPx, b.patterns.phasePeriodPx);
  EXPECT_EQ(a.schedule, b.schedule);
  ASSERT_EQ(a.heads.size(), b.heads.size());
  for (std::size_t i = 0; i < a.heads.size(); ++i) {
    const Head& x = a.heads[i];
    const Head& y = b.heads[i];
    const std::string where = "heads[" + std::to_string(i) + "] " + x.id;
    EXPECT_EQ(x.id, y.id) << where;
    EXPECT_EQ(x.serial, y.serial) << where;
    expectSamePose(x.worldFromCamera, y.worldFromCamera, where + " camera pose");
    expectSameModel(x.camera.model, y.camera.model, where + " camera");
    EXPECT_EQ(x.camera.fps, y.camera.fps) << where;
    EXPECT_EQ(x.camera.exposureUs, y.camera.exposureUs) << where;
    expectSameModel(x.projector.model, y.projector.model, where + " projector");
    expectSamePose(x.projector.cameraFromProjector, y.projector.cameraFromProjector, where + " projector pose");
  }
}

class ShippedRigJson : public testing::TestWithParam<std::string> {};

TEST_P(ShippedRigJson, RoundTripsThroughJsonValues) {
  const RigDefinition rig = shippedRig(GetParam());
  const auto back = rigFromJson(rigToJson(rig), "rig");
  ASSERT_TRUE(back) << back.error().message;
  expectSameRig(rig, *back);
}

TEST_P(ShippedRigJson, RoundTripsThroughJsonText) {
  const RigDefinition rig = shippedRig(GetParam());
  const auto back = rigFromJson(json::parse(rigToJson(rig).dump()), "rig");
  ASSERT_TRUE(back) << back.error().message;
  expectSameRig(rig, *back);
}

INSTANTIATE_TEST_SUITE_P(Rigs, ShippedRigJson, testing::Values("tc2-12.toml", "tc2-12-test.toml"));

TEST(RigJson, HoldsResolvedPoses) {
  const RigDefinition rig = shippedRig("tc2-12-test.toml");
  ASSERT_FALSE(rig.heads.empty());
  const json j = rigToJson(rig);
  const json& head = j.at("heads").at(0);
  EXPECT_EQ(head.at("id"), "front-low");
  EXPECT_EQ(head.at("position_mm"), json({0.0, 350.0, 1100.0}));
  // The front camera looks along -Z with image +x along world +X and image +y down: rows of R.
  EXPECT_EQ(head.at("rotation"), json({{1.0, 0.0, 0.0}, {0.0, -1.0, 0.0}, {0.0, 0.0, -1.0}}));
  EXPECT_EQ(head.at("projector").at("position_mm"), json({250.0, 0.0, 0.0}));
  EXPECT_EQ(j.at("schedule").size(), rig.schedule.size());
}

// --- Rejected JSON ----------------------------------------------------------------------------

struct BrokenJson {
  const char* name;
  void (*edit)(json&);  // applied to the JSON of the shipped test rig
  const char* message;  // the message must begin with this
};

void PrintTo(const BrokenJson& c, std::ostream* os) { *os << c.name; }

json& head(json& rig, std::size_t i) { return rig["heads"][i]; }

const BrokenJson kBrokenJson[] = {
    {"MissingFocalLength", [](json& j) { head(j, 0)["camera"].erase("fx"); }, "rig.heads[0].camera.fx: missing"},
    {"FocalLengthAsString", [](json& j) { head(j, 0)["camera"]["fx"] = "250"; },
     "rig.heads[0].camera.fx: must be a number"},
    {"FractionalProjectorWidth", [](json& j) { head(j, 3)["projector"]["width"] = 256.5; },
     "rig.heads[3].projector.width: must be a whole number"},
    {"ExposureOfZero", [](json& j) { head(j, 1)["camera"]["exposure_us"] = 0; },
     "rig.heads[1].camera.exposure_us: must be in 1..10000000"},
    {"DistortionOfFourNumbers", [](json& j) { head(j, 2)["camera"]["distortion"].erase(4); },
     "rig.heads[2].camera.distortion: must hold 5 numbers"},
    {"PositionOfTwoNumbers", [](json& j) { head(j, 0)["position_mm"] = {1.0, 2.0}; },
     "rig.heads[0].position_mm: must hold 3 numbers"},
    {"MissingName", [](json& j) { j.erase("name"); }, "rig.name: missing"},
    {"VolumeNotAnObject", [](json& j) { j["volume"] = 600; }, "rig.volume: must be an object"},
    {"HeadNotAnObject", [](json& j) { head(j, 1) = "front-mid"; }, "rig.heads[1]: must be an object"},
    {"TooManyGrayBits", [](json& j) { j["patterns"]["gray_bits"] = 17; }, "rig.patterns.gray_bits: must be in 1..16"},
    {"RotationOfTwoRows", [](json& j) { head(j, 0)["rotation"].erase(2); },
     "rig.heads[0].rotation: must be 3 rows of 3 numbers"},
    {"ScaledRotation", [](json& j) { head(j, 2)["rotation"][0][0] = 2.0; },
     "rig.heads[2].rotation: must be a proper rotation matrix"},
    {"MirroringRotation",
     [](json& j) {
       for (auto& row : head(j, 4)["rotation"]) row[0] = -row[0].get<double>();
     },
     "rig.heads[4].rotation: must be a proper rotation matrix"},
    {"SkewedProjectorRotation", [](json& j) { head(j, 5)["projector"]["rotation"][1][0] = 0.1; },
     "rig.heads[5].projector.rotation: must be a proper rotation matrix"},
    {"GroupOfNumbers", [](json& j) { j["schedule"][1] = {1, 2}; }, "rig.schedule[1]: must be an array of head ids"},
    // What validate() finds comes back under the path given.
    {"DuplicateHeadId", [](json& j) { head(j, 1)["id"] = "front-low"; },
     "rig: heads[1] (front-low).id: duplicate head id"},
    // Without the last group, ["left-mid", "right-mid"]; left-mid comes first among the heads.
    {"HeadInNoGroup", [](json& j) { j["schedule"].erase(j["schedule"].size() - 1); },
     "rig: capture.schedule: head 'left-mid' is in no group"},
};

class BrokenRigJson : public testing::TestWithParam<BrokenJson> {};

TEST_P(BrokenRigJson, IsRejectedNamingTheJsonPath) {
  json j = rigToJson(shippedRig("tc2-12-test.toml"));
  ASSERT_TRUE(rigFromJson(j, "rig")) << "the unedited JSON must load";
  GetParam().edit(j);
  const auto rig = rigFromJson(j, "rig");
  ASSERT_FALSE(rig) << "the broken JSON was accepted";
  EXPECT_EQ(rig.error().code, ErrorCode::InvalidInput);
  EXPECT_TRUE(rig.error().message.starts_with(GetParam().message)) << rig.error().message;
}

INSTANTIATE_TEST_SUITE_P(Documents, BrokenRigJson, testing::ValuesIn(kBrokenJson),
                         [](const auto& testCase) { return std::string(testCase.param.name); });

TEST(RigJson, RejectsADocumentThatIsNoObject) {
  const auto rig = rigFromJson(json::array(), "rig");
  ASSERT_FALSE(rig);
  EXPECT_EQ(rig.error().message, "rig: must be an object");
}

}  // namespace
}  // namespace scanstation
