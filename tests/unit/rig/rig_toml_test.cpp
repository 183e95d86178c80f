#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <ostream>
#include <set>
#include <string>
#include <utility>

#include "scanstation/common/files.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation {
namespace {

std::string sourcePath(const std::string& relative) { return std::string(SCANSTATION_SOURCE_DIR) + "/" + relative; }

// The shipped test rig as text, the base that the broken definitions below are edited from.
const std::string& testRigText() {
  static const std::string text = readFile(sourcePath("config/rigs/tc2-12-test.toml")).value();
  return text;
}

// 1-based line of the last occurrence of `needle` (which must occur) in `text`.
int lineOfLast(const std::string& text, const std::string& needle) {
  const std::size_t at = text.rfind(needle);
  EXPECT_NE(at, std::string::npos) << "no '" << needle << "' in the text";
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// Head ids of the shipped rigs are "<tower>-<level>": "front-low", "left-high", ...
std::pair<std::string, std::string> towerAndLevel(const std::string& id) {
  const std::size_t dash = id.find('-');
  return {id.substr(0, dash), dash == std::string::npos ? "" : id.substr(dash + 1)};
}

Eigen::Vector2d horizontal(const Eigen::Vector3d& v) { return {v.x(), v.z()}; }

// --- The shipped rigs -----------------------------------------------------------------------

struct ShippedRigCase {
  std::string file;
  std::string name;
  int framesPerGroup;     // 2 references + 2 per Gray bit + the phase steps
  double fps;             // of every camera
  double captureSeconds;  // the whole schedule, to the millisecond
};

void PrintTo(const ShippedRigCase& c, std::ostream* os) { *os << c.file; }

class ShippedRig : public testing::TestWithParam<ShippedRigCase> {
 protected:
  void SetUp() override {
    auto loaded = loadRigToml(sourcePath("config/rigs/" + GetParam().file));
    ASSERT_TRUE(loaded) << loaded.error().message;
    rig_ = std::move(*loaded);
  }

  // The heads of one tower, by the tower's name.
  std::vector<const Head*> tower(const std::string& name) const {
    std::vector<const Head*> heads;
    for (const Head& head : rig_.heads) {
      if (towerAndLevel(head.id).first == name) heads.push_back(&head);
    }
    return heads;
  }

  RigDefinition rig_;
};

const std::map<std::string, Eigen::Vector3d> kTowerDirections{
    {"front", Eigen::Vector3d::UnitZ()},
    {"left", Eigen::Vector3d::UnitX()},
    {"back", -Eigen::Vector3d::UnitZ()},
    {"right", -Eigen::Vector3d::UnitX()},
};

TEST_P(ShippedRig, HasTwelveHeadsOnFourTowersAtThreeLevels) {
  EXPECT_EQ(rig_.name, GetParam().name);
  EXPECT_EQ(rig_.volume.radiusMm, 600);
  EXPECT_EQ(rig_.volume.heightMm, 2000);
  ASSERT_EQ(rig_.heads.size(), 12u);

  std::set<std::pair<std::string, std::string>> places;
  std::map<std::string, std::set<double>> heightsOfLevel;
  for (const Head& head : rig_.heads) {
    const auto [towerName, level] = towerAndLevel(head.id);
    ASSERT_TRUE(kTowerDirections.contains(towerName)) << head.id;
    const Eigen::Vector3d& c = head.worldFromCamera.translation;
    const Eigen::Vector3d expected = 1100 * kTowerDirections.at(towerName);
    EXPECT_LT((horizontal(c) - horizontal(expected)).norm(), 1e-9) << head.id << " stands at " << c.transpose();
    places.emplace(towerName, level);
    heightsOfLevel[level].insert(c.y());
  }
  EXPECT_EQ(places.size(), 12u) << "each tower has one head at each level";
  ASSERT_EQ(heightsOfLevel.size(), 3u);
  for (const auto& [level, heights] : heightsOfLevel) EXPECT_EQ(heights.size(), 1u) << level << " heads differ in height";
  const double low = *heightsOfLevel["low"].begin(), mid = *heightsOfLevel["mid"].begin(),
               high = *heightsOfLevel["high"].begin();
  EXPECT_LT(0, low);
  EXPECT_LT(low, mid);
  EXPECT_LT(mid, high);
  EXPECT_LT(high, rig_.volume.heightMm);
}

TEST_P(ShippedRig, EveryHeadFiresOnceAndTheCaptureTakesUnderTwoSeconds) {
  std::size_t scheduled = 0;
  for (const auto& group : rig_.schedule) scheduled += group.size();
  EXPECT_EQ(scheduled, rig_.heads.size());
  for (const Head& head : rig_.heads) EXPECT_TRUE(rig_.groupOf(head.id).has_value()) << head.id;

  ASSERT_EQ(rig_.schedule.size(), 6u);
  EXPECT_EQ(rig_.patterns.frameCount(), GetParam().framesPerGroup);
  ASSERT_FALSE(rig_.heads.empty());
  const double fps = rig_.heads.front().camera.fps;
  EXPECT_EQ(fps, GetParam().fps);
  for (const Head& head : rig_.heads) EXPECT_EQ(head.camera.fps, fps) << head.id;
  for (std::size_t g = 0; g < rig_.schedule.size(); ++g)
    EXPECT_NEAR(rig_.groupDurationSeconds(g), GetParam().framesPerGroup / fps, 1e-12) << "group " << g;
  // tc2-12: 6 groups x 22 frames = 132 frames at 90 fps = 1.467 s; the test rig: 6 x 18 at 90 fps = 1.2 s.
  EXPECT_NEAR(rig_.captureDurationSeconds(), double(rig_.schedule.size()) * GetParam().framesPerGroup / fps, 1e-12);
  EXPECT_NEAR(rig_.captureDurationSeconds(), GetParam().captureSeconds, 0.0005);
  EXPECT_LE(rig_.captureDurationSeconds(), 2.0);
}

// Light reaches far through the gaps between arms, torso and legs: the only safe partners are a
// low head and the high head of the opposite tower, and the two opposite mid heads.
TEST_P(ShippedRig, HeadsThatFireTogetherAreALowAndTheOppositeHighHeadOrTheTwoOppositeMidHeads) {
  const std::set<std::pair<std::string, std::string>> opposite{{"back", "front"}, {"left", "right"}};
  for (const auto& group : rig_.schedule) {
    ASSERT_EQ(group.size(), 2u) << "a group of " << group.size() << " heads, from " << group.front();
    auto [towerA, levelA] = towerAndLevel(group[0]);
    auto [towerB, levelB] = towerAndLevel(group[1]);
    if (towerA > towerB) std::swap(towerA, towerB);
    if (levelA > levelB) std::swap(levelA, levelB);
    EXPECT_TRUE(opposite.contains({towerA, towerB})) << group[0] << " and " << group[1] << " are not on opposite towers";
    const bool lowAndHigh = levelA == "high" && levelB == "low";
    const bool bothMid = levelA == "mid" && levelB == "mid";
    EXPECT_TRUE(lowAndHigh || bothMid) << group[0] << " and " << group[1] << " light what the other sees";
  }
}

TEST_P(ShippedRig, EveryCameraLooksAtThePlatformAxis) {
  for (const Head& head : rig_.heads) {
    const Eigen::Vector2d axis = horizontal(head.worldFromCamera.rotation.col(2));
    const Eigen::Vector2d towardCentre = -horizontal(head.worldFromCamera.translation);
    EXPECT_GT(axis.norm(), 0.95) << head.id << " looks too steeply";
    EXPECT_NEAR(axis.normalized().dot(towardCentre.normalized()), 1.0, 1e-12) << head.id;
  }
}

TEST_P(ShippedRig, EveryCameraSeesThePlatformCentreAtItsOwnHeight) {
  for (const Head& head : rig_.heads) {
    const CameraModel& camera = head.camera.model;
    const Eigen::Vector3d centre(0, head.worldFromCamera.translation.y(), 0);
    const auto pixel = camera.project(head.worldFromCamera.applyInverse(centre));
    ASSERT_TRUE(pixel.has_value()) << head.id << ": the centre is behind the camera";
    EXPECT_TRUE(camera.contains(*pixel)) << head.id << " sees the centre at " << pixel->transpose();
    // The platform axis lies in the camera's vertical plane of symmetry: on the middle column.
    EXPECT_NEAR(pixel->x(), camera.cx, 1e-6) << head.id;
  }
}

TEST_P(ShippedRig, EachTowerSeesThePlatformAxisFromTheFloorToTheTopOfTheVolume) {
  for (const auto& [name, direction] : kTowerDirections) {
    const auto heads = tower(name);
    ASSERT_EQ(heads.size(), 3u) << name;
    for (double y = 0; y <= rig_.volume.heightMm; y += 25) {
      const bool seen = std::ranges::any_of(heads, [&](const Head* head) {
        const auto pixel = head->camera.model.project(head->worldFromCamera.applyInverse({0, y, 0}));
        return pixel && head->camera.model.contains(*pixel);
      });
      EXPECT_TRUE(seen) << "no camera of the " << name << " tower sees the axis at Y = " << y;
    }
  }
}

TEST_P(ShippedRig, ProjectorsSitBesideTheirCamerasAndAreUpright) {
  for (const Head& head : rig_.heads) {
    const Pose& p = head.projector.cameraFromProjector;
    EXPECT_LT((p.translation - Eigen::Vector3d(250, 0, 0)).norm(), 1e-12) << head.id;
    // Toed in to meet the camera's optical axis 1100 mm ahead, with its rows level with the camera's.
    EXPECT_LT((p.rotation.col(2) - (Eigen::Vector3d(0, 0, 1100) - p.translation).normalized()).norm(), 1e-12) << head.id;
    EXPECT_LT((p.rotation.col(1) - Eigen::Vector3d::UnitY()).norm(), 1e-12) << head.id;
  }
}

TEST_P(ShippedRig, EveryProjectorLightsTheCameraAxisAt1100MmNearItsCentre) {
  for (const Head& head : rig_.heads) {
    const CameraModel& projector = head.projector.model;
    const Pose world = head.worldFromProjector();
    const Eigen::Vector3d onAxis = head.worldFromCamera.apply({0, 0, 1100});
    const auto pixel = projector.project(world.applyInverse(onAxis));
    ASSERT_TRUE(pixel.has_value()) << head.id;
    EXPECT_TRUE(projector.contains(*pixel)) << head.id;
    EXPECT_LT((*pixel - Eigen::Vector2d(projector.cx, projector.cy)).norm(), 0.5) << head.id << ": " << pixel->transpose();
    // Upright: a point 100 mm higher is lit by a higher projector row.
    const auto above = projector.project(world.applyInverse(onAxis + Eigen::Vector3d(0, 100, 0)));
    ASSERT_TRUE(above.has_value()) << head.id;
    EXPECT_LT(above->y(), pixel->y() - 10) << head.id;
  }
}

INSTANTIATE_TEST_SUITE_P(Rigs, ShippedRig,
                         testing::Values(ShippedRigCase{"tc2-12.toml", "tc2-12", 22, 90, 1.467},
                                         ShippedRigCase{"tc2-12-test.toml", "tc2-12-test", 18, 90, 1.2}),
                         [](const auto& testCase) { return std::string(testCase.param.name == "tc2-12" ? "Tc2_12" : "Tc2_12Test"); });

// --- Optional keys and files ----------------------------------------------------------------

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "no '" << from << "' in the text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(RigToml, SerialAndDistortionMayBeLeftOut) {
  std::string text = replaced(testRigText(), "serial = \"TC2-H01\"\n", "");
  text = replaced(text, "distortion = [0.01, 0.0, 0.0, 0.0, 0.0]\n", "");
  const auto rig = parseRigToml(text, "optional.toml");
  ASSERT_TRUE(rig) << rig.error().message;
  EXPECT_EQ(rig->heads[0].serial, "");
  EXPECT_EQ(rig->heads[1].serial, "TC2-H02");
  EXPECT_EQ(rig->heads[0].projector.model.distortion, (std::array<double, 5>{}));
  EXPECT_EQ(rig->heads[0].camera.model.distortion[0], -0.08);
}

TEST(RigToml, LoadNamesTheFileTheLineAndTheKey) {
  const std::string path = sourcePath("tests/data/rigs/unknown-camera-key.toml");
  const auto text = readFile(path);
  ASSERT_TRUE(text) << text.error().message;
  const auto rig = loadRigToml(path);
  ASSERT_FALSE(rig);
  EXPECT_EQ(rig.error().code, ErrorCode::InvalidInput);
  EXPECT_EQ(rig.error().message, path + ":" + std::to_string(lineOfLast(*text, "focal_length_mm")) +
                                     ": cameras.head-camera.focal_length_mm: unknown key");
}

TEST(RigToml, LoadOfAMissingFileSaysSo) {
  const std::string path = sourcePath("tests/data/rigs/no-such-rig.toml");
  const auto rig = loadRigToml(path);
  ASSERT_FALSE(rig);
  EXPECT_EQ(rig.error().code, ErrorCode::NotFound);
  EXPECT_NE(rig.error().message.find(path), std::string::npos) << rig.error().message;
}

// The cameras' rate sets the longest exposure: a whole frame period, to the microsecond below.
TEST(RigToml, AnExposureMayLastAWholeFramePeriodButNoLonger) {
  const auto shipped = parseRigToml(testRigText(), "tc2-12-test.toml");
  ASSERT_TRUE(shipped) << shipped.error().message;
  ASSERT_FALSE(shipped->heads.empty());
  const CameraSpec& camera = shipped->heads[0].camera;
  const int periodUs = static_cast<int>(1e6 / camera.fps);
  const std::string from = "exposure_us = " + std::to_string(camera.exposureUs) + "\n";

  const auto whole = parseRigToml(replaced(testRigText(), from, "exposure_us = " + std::to_string(periodUs) + "\n"),
                                  "whole.toml");
  ASSERT_TRUE(whole) << whole.error().message;
  EXPECT_EQ(whole->heads[0].camera.exposureUs, periodUs);

  const std::string longer = replaced(testRigText(), from, "exposure_us = " + std::to_string(periodUs + 1) + "\n");
  const auto rejected = parseRigToml(longer, "broken.toml");
  ASSERT_FALSE(rejected) << "an exposure of " << periodUs + 1 << " us was accepted at " << camera.fps << " fps";
  EXPECT_EQ(rejected.error().code, ErrorCode::InvalidInput);
  EXPECT_EQ(rejected.error().message, "broken.toml:" + std::to_string(lineOfLast(longer, "exposure_us")) +
                                          ": heads[0] (front-low).camera.exposure_us: must be positive and fit in "
                                          "one frame period (" + std::to_string(periodUs) + " us)");
}

// --- Broken definitions ---------------------------------------------------------------------

struct BrokenRig {
  const char* name;
  // The first occurrence of `from` in the shipped test rig is replaced by `to`; with no `from`,
  // `to` is the whole document.
  const char* from;
  const char* to;
  ErrorCode code;
  const char* keyPath;  // the message must begin "broken.toml:<line>: <keyPath>: "
  const char* what;     // and say this
  // The line is that of this text's last occurrence in the edited document; nullptr where the
  // test does not pin the line.
  const char* lineOf;
};

void PrintTo(const BrokenRig& c, std::ostream* os) { *os << c.name; }

constexpr ErrorCode kInvalid = ErrorCode::InvalidInput;

const BrokenRig kBrokenRigs[] = {
    // Keys the loader does not know.
    {"UnknownTopLevelKey", "name = \"tc2-12-test\"\n", "name = \"tc2-12-test\"\ncolour = \"blue\"\n", kInvalid,
     "colour", "unknown key", "colour ="},
    {"UnknownKeyInAHead", "serial = \"TC2-H04\"\n", "serial = \"TC2-H04\"\nlens = \"wide\"\n", kInvalid,
     "heads[3].lens", "unknown key", "lens ="},
    {"UnknownKeyInACameraModel", "exposure_us = 8000\n", "exposure_us = 8000\nshutter = \"global\"\n", kInvalid,
     "cameras.head-camera.shutter", "unknown key", "shutter ="},
    // Missing values and wrong types.
    {"MissingPosition", "position_mm = [0, 1700, 1100]\n", "", kInvalid, "heads[2].position_mm", "missing value",
     "[[heads]]\nid = \"front-high\""},
    {"StringWhereANumberBelongs", "radius_mm = 600", "radius_mm = \"600\"", kInvalid, "volume.radius_mm",
     "must be a number", "radius_mm ="},
    {"FractionWhereAWholeNumberBelongs", "width = 320", "width = 320.5", kInvalid, "cameras.head-camera.width",
     "must be a whole number", "width = 320.5"},
    {"PositionOfTwoNumbers", "position_mm = [1100, 350, 0]", "position_mm = [1100, 350]", kInvalid,
     "heads[3].position_mm", "must be an array of 3 numbers", "position_mm = [1100, 350]"},
    {"DistortionOfFourNumbers", "distortion = [-0.08, 0.02, 0.0, 0.0, 0.0]", "distortion = [-0.08, 0.02, 0.0, 0.0]",
     kInvalid, "cameras.head-camera.distortion", "must be an array of 5 numbers", "distortion = [-0.08"},
    {"InfinitePhasePeriod", "phase_period_px = 16", "phase_period_px = inf", kInvalid, "patterns.phase_period_px",
     "must be a finite number", "phase_period_px"},
    {"NanInAPosition", "position_mm = [-1100, 1000, 0]", "position_mm = [-1100, nan, 0]", kInvalid,
     "heads[10].position_mm", "finite", "nan"},
    {"UnknownCameraModel", "camera = \"head-camera\"", "camera = \"head-cam\"", kInvalid, "heads[0].camera",
     "no camera model 'head-cam'", "head-cam\""},
    {"UnknownProjectorModel", "projector = \"head-projector\"", "projector = \"beamer\"", kInvalid,
     "heads[0].projector", "no projector model 'beamer'", "beamer"},
    {"UnsupportedVersion", "version = 1", "version = 2", ErrorCode::Unsupported, "version",
     "version 2 is not supported", "version ="},
    {"OtherFormat", "format = \"scanstation-rig\"", "format = \"scanstation-recording\"", kInvalid, "format",
     "must be \"scanstation-rig\"", "format ="},
    {"MalformedSyntax", "[volume]", "[volume", kInvalid, "", "expected ']'", "[volume"},
    {"EmptyFile", nullptr, "", kInvalid, "version", "missing value", nullptr},
    // Heads that cannot work where they stand.
    {"CameraLookingAway", "position_mm = [1100, 1000, 0]\nlook_at_mm = [0, 1000, 0]",
     "position_mm = [1100, 1000, 0]\nlook_at_mm = [2200, 1000, 0]", kInvalid, "heads[4] (left-mid)",
     "cannot see the scan volume", "[[heads]]\nid = \"left-mid\""},
    {"LookAtItsOwnPosition", "position_mm = [0, 350, 1100]\nlook_at_mm = [0, 350, 0]",
     "position_mm = [0, 350, 1100]\nlook_at_mm = [0, 350, 1100]", kInvalid, "heads[0].look_at_mm",
     "must differ from position_mm", "look_at_mm = [0, 350, 1100]"},
    {"CameraInsideTheVolume", "position_mm = [1100, 350, 0]", "position_mm = [500, 350, 0]", kInvalid,
     "heads[3] (left-low).position_mm", "inside the scan volume", "position_mm = [500, 350, 0]"},
    {"ProjectorConvergingBehind", "projector_converge_mm = 1100", "projector_converge_mm = -5", kInvalid,
     "heads[0].projector_converge_mm", "must be positive", "= -5"},
    {"PrincipalPointOutsideTheImage", "cx = 159.5", "cx = 400", kInvalid, "heads[0] (front-low).camera",
     "principal point", nullptr},
    {"ExposureLongerThanTheFramePeriod", "exposure_us = 8000", "exposure_us = 20000", kInvalid,
     "heads[0] (front-low).camera.exposure_us", "must be positive and fit in one frame period", "exposure_us"},
    {"FrameRateOfZero", "fps = 90", "fps = 0", kInvalid, "heads[0] (front-low).camera.fps", "must be in (0, 1000]",
     "fps = 0"},
    // Ids and serials.
    {"DuplicateHeadId", "id = \"back-mid\"", "id = \"front-mid\"", kInvalid, "heads[7] (front-mid).id",
     "duplicate head id 'front-mid'", "id = \"front-mid\""},
    {"DuplicateSerial", "serial = \"TC2-H08\"", "serial = \"TC2-H02\"", kInvalid, "heads[7] (back-mid).serial",
     "duplicate serial 'TC2-H02'", "serial = \"TC2-H02\""},
    {"HeadIdWithASpace", "id = \"front-low\"", "id = \"front low\"", kInvalid, "heads[0] (front low).id",
     "must not contain", "id = \"front low\""},
    // The schedule.
    {"ScheduleNamesAnUnknownHead", "[\"front-mid\", \"back-mid\"]", "[\"front-mid\", \"back-mid\", \"top-centre\"]",
     kInvalid, "capture.schedule[4]", "unknown head 'top-centre'", "top-centre"},
    {"HeadInTwoGroups", "[\"left-mid\", \"right-mid\"]", "[\"left-mid\", \"right-mid\", \"front-mid\"]", kInvalid,
     "capture.schedule[5]", "head 'front-mid' is scheduled twice", "[\"left-mid\""},
    {"HeadInNoGroup", "[\"left-mid\", \"right-mid\"]", "[\"left-mid\"]", kInvalid, "capture.schedule",
     "head 'right-mid' is in no group", "schedule = ["},
    {"EmptyGroup", "[\"left-mid\", \"right-mid\"],", "[\"left-mid\", \"right-mid\"],\n  [],", kInvalid,
     "capture.schedule[6]", "empty group", "[],"},
    {"GroupThatIsNoArray", "[\"left-mid\", \"right-mid\"],", "\"left-mid\",", kInvalid, "capture.schedule[5]",
     "must be an array of head ids", "\"left-mid\","},
    // The pattern set against the projectors.
    {"GrayBitsTooManyForTheProjector", "gray_bits = 6", "gray_bits = 9", kInvalid, "patterns.gray_bits",
     "narrower than a pixel", "gray_bits"},
    {"GrayStripesWiderThanThePhasePeriod", "gray_bits = 6", "gray_bits = 3", kInvalid, "patterns.phase_period_px",
     "wider than the phase period", "phase_period_px"},
};

class BrokenRigToml : public testing::TestWithParam<BrokenRig> {};

TEST_P(BrokenRigToml, IsRejectedNamingTheKey) {
  const BrokenRig& c = GetParam();
  std::string text = c.to;
  if (c.from != nullptr) {
    ASSERT_NE(testRigText().find(c.from), std::string::npos) << "the shipped test rig no longer holds: " << c.from;
    text = replaced(testRigText(), c.from, c.to);
  }
  const auto rig = parseRigToml(text, "broken.toml");
  ASSERT_FALSE(rig) << "the broken definition was accepted";
  const std::string& message = rig.error().message;
  EXPECT_EQ(rig.error().code, c.code) << message;
  const std::string key = *c.keyPath == '\0' ? "" : std::string(c.keyPath) + ": ";
  if (c.lineOf != nullptr) {
    const std::string place = "broken.toml:" + std::to_string(lineOfLast(text, c.lineOf)) + ": ";
    EXPECT_TRUE(message.starts_with(place + key)) << "expected '" << place << key << "...', got: " << message;
  } else {
    EXPECT_TRUE(message.starts_with("broken.toml")) << message;
    EXPECT_NE(message.find(key), std::string::npos) << message;
  }
  EXPECT_NE(message.find(c.what), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(Definitions, BrokenRigToml, testing::ValuesIn(kBrokenRigs),
                         [](const auto& testCase) { return std::string(testCase.param.name); });

}  // namespace
}  // namespace scanstation
