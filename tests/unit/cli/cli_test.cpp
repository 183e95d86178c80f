// The scanstation tool as a user runs it: synth -> capture (replayed through the simulated
// rig) -> inspect, and a clear one-line failure for each kind of bad input.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "scanstation/common/files.hpp"
#include "scanstation/garment/garment_files.hpp"
#include "scanstation/io/cloud_ply.hpp"
#include "scanstation/io/recording.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = SCANSTATION_SOURCE_DIR;

struct CommandResult {
  int exitCode = -1;
  std::string output;  // stdout and stderr together
};

CommandResult run(const std::string& arguments) {
  const std::string command = std::string(SCANSTATION_CLI) + " " + arguments + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), int(buffer.size()), pipe) != nullptr) result.output += buffer.data();
  const int status = ::pclose(pipe);
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("scanstation-cli-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    synthesised_ = root_ / "synthesised";
    const CommandResult synth = run("synth --body " + (kSource / "tests/data/bodies/mh_male_average/body.obj").string() +
                          " --rig " + (kSource / "config/rigs/tc2-12-test.toml").string() + " --out " +
                          synthesised_.string() + " --seed 3 --drop-head left-high");
    ASSERT_EQ(synth.exitCode, 0) << synth.output;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static fs::path root_;
  static fs::path synthesised_;
};

fs::path Cli::root_;
fs::path Cli::synthesised_;

// A failure is one line, naming the command, and the exit code is not 0.
void expectOneLineFailure(const CommandResult& r, const std::string& command, const std::string& needle) {
  EXPECT_NE(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.rfind("scanstation " + command + ": ", 0), 0u) << r.output;
  EXPECT_EQ(std::ranges::count(r.output, '\n'), 1) << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
}

TEST_F(Cli, CaptureReproducesEveryFrameBitForBit) {
  const fs::path captured = root_ / "captured";
  const CommandResult capture = run("capture --rig sim:" + synthesised_.string() + " --out " + captured.string());
  ASSERT_EQ(capture.exitCode, 0) << capture.output;

  const auto original = Recording::open(synthesised_).value();
  const auto copy = Recording::open(captured).value();
  ASSERT_TRUE(copy.verify());
  ASSERT_EQ(copy.manifest().heads.size(), original.manifest().heads.size());
  EXPECT_EQ(copy.manifest().findHead("left-high"), nullptr) << "the dropped head stays dropped";
  for (const auto& head : original.manifest().heads) {
    const HeadRecording* other = copy.manifest().findHead(head.headId);
    ASSERT_NE(other, nullptr) << head.headId;
    ASSERT_EQ(other->frames.size(), head.frames.size());
    for (std::size_t i = 0; i < head.frames.size(); ++i) {
      EXPECT_EQ(other->frames[i].sha256, head.frames[i].sha256) << head.headId << " frame " << i;
      EXPECT_EQ(other->frames[i].timestampUs, head.frames[i].timestampUs);
      EXPECT_EQ(other->frames[i].exposureUs, head.frames[i].exposureUs);
      EXPECT_EQ(copy.loadFrame(*other, i).value(), original.loadFrame(head, i).value());
    }
  }
  EXPECT_NE(capture.output.find("no frames from left-high"), std::string::npos) << capture.output;
}

TEST_F(Cli, InspectSummarisesARecording) {
  const CommandResult inspect = run("inspect " + synthesised_.string());
  ASSERT_EQ(inspect.exitCode, 0) << inspect.output;
  EXPECT_NE(inspect.output.find("11 of 12 delivered frames"), std::string::npos) << inspect.output;
  EXPECT_NE(inspect.output.find("left-high"), std::string::npos);
  EXPECT_NE(inspect.output.find("dropped out"), std::string::npos);
  EXPECT_NE(inspect.output.find("coverage"), std::string::npos);
  EXPECT_NE(inspect.output.find("ground truth: body.obj"), std::string::npos);
}

TEST_F(Cli, InspectPrintsTheDefaultRigsCaptureDuration) {
  const CommandResult inspect = run("inspect " + (kSource / "config/rigs/tc2-12.toml").string());
  ASSERT_EQ(inspect.exitCode, 0) << inspect.output;
  EXPECT_NE(inspect.output.find("capture duration 1.467 s"), std::string::npos) << inspect.output;
}

TEST_F(Cli, AFaultDuringCaptureFailsAndLeavesNothingBehind) {
  const fs::path out = root_ / "faulted";
  const CommandResult r = run("capture --rig 'sim:" + synthesised_.string() + "?disconnect=front-mid:4' --out " + out.string());
  expectOneLineFailure(r, "capture", "front-mid");
  EXPECT_NE(r.output.find("disconnected after 4 frames"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(root_))
    EXPECT_EQ(entry.path().filename().string().find(".faulted"), std::string::npos) << "staging folder left: " << entry.path();
}

TEST_F(Cli, InspectRejectsACorruptedFrame) {
  const fs::path copy = root_ / "corrupted";
  fs::copy(synthesised_, copy, fs::copy_options::recursive);
  const fs::path frame = copy / "front-low/05-gray1-inv.png";
  {
    std::FILE* f = std::fopen(frame.c_str(), "r+b");
    ASSERT_NE(f, nullptr);
    std::fseek(f, 100, SEEK_SET);
    std::fputc(0x5a, f);
    std::fclose(f);
  }
  expectOneLineFailure(run("inspect " + copy.string()), "inspect", "05-gray1-inv.png: checksum mismatch");
}

TEST_F(Cli, ProcessTurnsARecordingIntoACloudAndAReport) {
  const fs::path out = root_ / "processed";
  const CommandResult r = run("process " + synthesised_.string() + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("head left-high: missing"), std::string::npos) << r.output;
  const auto cloud = readCloudPly(out / "cloud.ply");
  ASSERT_TRUE(cloud) << cloud.error().message;
  EXPECT_GT(cloud->points.size(), 20000u);
  EXPECT_EQ(cloud->heads.size(), 12u);
  for (const auto& p : cloud->points) {
    ASSERT_GT(p.position.y(), 5.f) << "the platform is removed";
    ASSERT_NEAR(p.normal.norm(), 1.f, 1e-4f);
  }
  const auto report = readFile(out / "report.json");
  ASSERT_TRUE(report);
  EXPECT_NE(report->find("\"format\": \"scanstation-scan-report\""), std::string::npos);
  EXPECT_NE(report->find("\"heads_missing\": [\n  \"left-high\""), std::string::npos) << *report;
}

TEST_F(Cli, ProcessFailsClearlyOnAnEmptyBoothAndLeavesNothing) {
  // A booth with nothing in it: a speck on the platform is all the "body" there is.
  const fs::path speck = root_ / "speck.obj";
  ASSERT_TRUE(writeFileAtomically(speck, std::string_view("v 0 1 0\nv 1 1 0\nv 0 1 1\nf 1 2 3\n")));
  const fs::path empty = root_ / "empty-booth";
  const CommandResult synth = run("synth --body " + speck.string() + " --rig " + (kSource / "config/rigs/tc2-12-test.toml").string() +
                                  " --out " + empty.string());
  ASSERT_EQ(synth.exitCode, 0) << synth.output;
  const fs::path out = root_ / "empty-processed";
  expectOneLineFailure(run("process " + empty.string() + " --out " + out.string()), "process", "no body in the booth");
  EXPECT_FALSE(fs::exists(out));
}

struct BadInput {
  const char* name;
  std::string arguments;
  const char* command;
  const char* needle;
};

TEST_F(Cli, EachBadInputGetsAOneLineReason) {
  const std::string body = (kSource / "tests/data/bodies/mh_male_average/body.obj").string();
  const std::string rig = (kSource / "config/rigs/tc2-12-test.toml").string();
  const std::string out = (root_ / "never").string();
  const std::vector<BadInput> cases = {
      {"missing body", "synth --body /nonexistent.obj --rig " + rig + " --out " + out, "synth", "/nonexistent.obj"},
      {"malformed body", "synth --body " + (kSource / "tests/data/malformed/obj/bad_index.obj").string() + " --rig " + rig + " --out " + out,
       "synth", "bad_index.obj:"},
      {"rig that is no TOML", "synth --body " + body + " --rig " + body + " --out " + out, "synth", "body.obj"},
      {"existing output", "synth --body " + body + " --rig " + rig + " --out " + synthesised_.string(), "synth", "already exists"},
      {"unknown head to drop", "synth --body " + body + " --rig " + rig + " --out " + out + " --drop-head nose", "synth", "nose"},
      {"unknown rig backend", "capture --rig usb:0 --out " + out, "capture", "unknown backend"},
      {"bad fault", "capture --rig 'sim:" + synthesised_.string() + "?explode=1' --out " + out, "capture", "explode"},
      {"missing recording", "capture --rig sim:/nonexistent --out " + out, "capture", "/nonexistent"},
      {"hardware wiring that is no TOML", "capture --rig hardware:" + body + " --out " + out, "capture", "body.obj"},
      {"devices of no wiring", "devices /nonexistent/station.toml", "devices", "/nonexistent/station.toml"},
      {"selftest of a rig file given as wiring", "selftest " + rig, "selftest", "unknown key"},
      {"not a recording", "inspect " + root_.string(), "inspect", "manifest.json"},
      {"process of no recording", "process /nonexistent --out " + out, "process", "/nonexistent"},
      {"process into an existing folder", "process " + synthesised_.string() + " --out " + synthesised_.string(), "process",
       "already exists"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    expectOneLineFailure(run(c.arguments), c.command, c.needle);
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, DevicesSaysWhatTheWiringNamesThatIsNotThere) {
  // No camera, controller or GPIO board is plugged into the machine the tests run on.
  const CommandResult r = run("devices " + (kSource / "config/stations/tc2-12-test.toml").string());
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("station wiring"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("head front-low: camera TC2-C01 is not plugged in"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPIO"), std::string::npos) << r.output;
}

TEST_F(Cli, BodyFromAMeshWritesItsThreeDocuments) {
  const fs::path out = root_ / "body-from-mesh";
  const CommandResult r = run("body " + (kSource / "tests/data/bodies/mh_female_average/body.obj").string() + " --from-mesh --out " +
                              out.string() + " --sector torso=12 --tolerance arms=0.1");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("stature 1605."), std::string::npos) << r.output;
  for (const char* file : {"body.ply", "semantic.json", "measurements.json"}) EXPECT_TRUE(fs::exists(out / file)) << file;
  const auto semantic = readFile(out / "semantic.json");
  ASSERT_TRUE(semantic);
  EXPECT_NE(semantic->find("\"sector_degrees\": 12.0"), std::string::npos) << "the LOD used is recorded";
}

TEST_F(Cli, BodyFromAScanOfTheSyntheticBooth) {
  const fs::path processed = root_ / "processed-for-body";
  ASSERT_EQ(run("process " + synthesised_.string() + " --out " + processed.string()).exitCode, 0);
  const fs::path out = root_ / "body-from-scan";
  const CommandResult r = run("body " + (processed / "cloud.ply").string() + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto measurements = readFile(out / "measurements.json");
  ASSERT_TRUE(measurements);
  EXPECT_NE(measurements->find("\"format\": \"scanstation-measurements\""), std::string::npos);
  EXPECT_NE(measurements->find("\"left_ankle\""), std::string::npos);
}

TEST_F(Cli, BodyRefusesBadInputInOneLine) {
  const std::string mesh = (kSource / "tests/data/bodies/mh_male_average/body.obj").string();
  expectOneLineFailure(run("body " + mesh + " --out " + (root_ / "b1").string()), "body", "--from-mesh");
  expectOneLineFailure(run("body " + mesh + " --from-mesh --out " + (root_ / "b2").string() + " --sector tail=3"), "body",
                       "'tail' is not a part");
  expectOneLineFailure(run("body " + mesh + " --from-mesh --out " + (root_ / "b3").string() + " --sector torso=120"), "body",
                       "out of range");
  expectOneLineFailure(run("body " + (kSource / "tests/data/malformed/obj").string() + "/missing.obj --from-mesh --out " +
                           (root_ / "b4").string()),
                       "body", "missing.obj");
  fs::create_directories(root_ / "b5");
  expectOneLineFailure(run("body " + mesh + " --from-mesh --out " + (root_ / "b5").string()), "body", "b5");
  EXPECT_FALSE(fs::exists(root_ / "b1"));
}

TEST_F(Cli, GarmentsListsTheLibraryWithItsParameters) {
  const CommandResult r = run("garments");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* garment : {"t_shirt:", "long_sleeved_top:", "tight_trousers:", "loose_trousers:", "shorts:"})
    EXPECT_NE(r.output.find(garment), std::string::npos) << garment;
  EXPECT_NE(r.output.find("hem "), std::string::npos);
  EXPECT_NE(r.output.find("range"), std::string::npos);
}

TEST_F(Cli, DressFitsTrousersAndATShirtOverThemAndRefusesBadRequests) {
  const fs::path body = root_ / "dress-body";
  ASSERT_EQ(run("body " + (kSource / "tests/data/bodies/mh_male_average/body.obj").string() + " --from-mesh --out " + body.string()).exitCode, 0);
  const fs::path trousers = root_ / "trousers";
  const CommandResult t = run("dress " + body.string() + " --garment tight_trousers --param ease=10 --out " + trousers.string());
  ASSERT_EQ(t.exitCode, 0) << t.output;
  for (const char* file : {"garment.ply", "garment.json", "scene.glb", "scene.obj", "scene.mtl"}) EXPECT_TRUE(fs::exists(trousers / file)) << file;
  const fs::path shirt = root_ / "shirt";
  const CommandResult s =
      run("dress " + body.string() + " --garment t_shirt --stroke hem=-150,1000:150,1002 --layer-over " + trousers.string() + " --out " + shirt.string());
  ASSERT_EQ(s.exitCode, 0) << s.output;
  const auto json = readFile(shirt / "garment.json");
  ASSERT_TRUE(json);
  EXPECT_NE(json->find("\"hem\": 1001.0"), std::string::npos) << *json;
  EXPECT_NE(json->find("\"worn_over\": \"" + trousers.string()), std::string::npos) << *json;

  expectOneLineFailure(run("dress " + body.string() + " --garment cape --out " + (root_ / "d1").string()), "dress", "unknown garment 'cape'");
  expectOneLineFailure(run("dress " + body.string() + " --garment t_shirt --param ease=300 --out " + (root_ / "d2").string()), "dress",
                       "ease = 300.0 mm is out of range");
  expectOneLineFailure(run("dress " + body.string() + " --garment t_shirt --param ease --out " + (root_ / "d3").string()), "dress",
                       "expected NAME=VALUE");
  expectOneLineFailure(run("dress " + body.string() + " --garment t_shirt --stroke hem=500,1000:600,1001 --out " + (root_ / "d4").string()), "dress",
                       "misses the body");
  expectOneLineFailure(run("dress " + body.string() + " --garment t_shirt --stroke waist=-100,1000:100,1000 --out " + (root_ / "d5").string()),
                       "dress", "has no edge 'waist'");
  expectOneLineFailure(run("dress " + (root_ / "nobody").string() + " --garment t_shirt --out " + (root_ / "d6").string()), "dress", "nobody");
  expectOneLineFailure(run("dress " + body.string() + " --garment t_shirt --layer-over " + body.string() + " --out " + (root_ / "d7").string()),
                       "dress", "garment.json");
  for (const char* d : {"d1", "d2", "d3", "d4", "d5", "d6", "d7"}) EXPECT_FALSE(fs::exists(root_ / d)) << d;
}

TEST_F(Cli, SketchMakesAGarmentFromStrokesEditsItsControlPointsAndRefusesBadInput) {
  const fs::path body = root_ / "sketch-body";
  ASSERT_EQ(run("body " + (kSource / "tests/data/bodies/mh_male_average/body.obj").string() + " --from-mesh --out " + body.string()).exitCode, 0);
  const fs::path skirt = root_ / "skirt";
  const CommandResult made = run("sketch " + body.string() + " --strokes " + (kSource / "tests/data/sketches/skirt.json").string() + " --out " + skirt.string());
  ASSERT_EQ(made.exitCode, 0) << made.output;
  EXPECT_NE(made.output.find("sketched_skirt"), std::string::npos) << made.output;
  for (const char* file : {"garment.ply", "garment.json", "scene.glb", "scene.obj", "scene.mtl"}) EXPECT_TRUE(fs::exists(skirt / file)) << file;
  const garment::Garment before = garment::readGarment(skirt).value();
  ASSERT_TRUE(before.sketch.has_value());
  ASSERT_FALSE(before.sketch->curves.empty());

  // Curve 0's point 2, 30 mm further out to the left.
  const body::Point2 at = before.sketch->curves[0].spline.controls[2];
  const fs::path edited = root_ / "skirt-edited";
  const CommandResult e = run(fmt::format("sketch {} --edit {} --move 0:2={},{} --out {}", body.string(), skirt.string(), at.x() - 30, at.y(), edited.string()));
  ASSERT_EQ(e.exitCode, 0) << e.output;
  const garment::Garment after = garment::readGarment(edited).value();
  EXPECT_NEAR(after.sketch->curves[0].spline.controls[2].x(), at.x() - 30, 0.01f);
  EXPECT_NEAR(after.sketch->curves[0].spline.controls[3].x(), before.sketch->curves[0].spline.controls[3].x(), 0.01f);

  // A skirt over shorts, edited: the edit is still worn over the shorts.
  const fs::path shorts = root_ / "shorts";
  ASSERT_EQ(run("dress " + body.string() + " --garment shorts --out " + shorts.string()).exitCode, 0);
  const fs::path over = root_ / "skirt-over";
  ASSERT_EQ(run("sketch " + body.string() + " --strokes " + (kSource / "tests/data/sketches/skirt.json").string() + " --layer-over " + shorts.string() +
                " --out " + over.string()).exitCode, 0);
  const fs::path overEdited = root_ / "skirt-over-edited";
  const CommandResult oe = run(fmt::format("sketch {} --edit {} --move 0:2={},{} --out {}", body.string(), over.string(), at.x() - 20, at.y(), overEdited.string()));
  ASSERT_EQ(oe.exitCode, 0) << oe.output;
  EXPECT_EQ(garment::readGarmentRecord(overEdited).value().wornOver, shorts.string());

  const std::string strokes = (kSource / "tests/data/malformed/strokes").string();
  const auto refused = [&](const std::string& arguments, const std::string& needle) {
    expectOneLineFailure(run("sketch " + body.string() + " " + arguments + " --out " + (root_ / "refused").string()), "sketch", needle);
    EXPECT_FALSE(fs::exists(root_ / "refused"));
  };
  refused("--strokes " + strokes + "/truncated.json", "truncated.json: not valid JSON");
  refused("--strokes " + strokes + "/nan.json", "nan.json: not valid JSON");
  refused("--strokes " + strokes + "/wrong_format.json", "is not scanstation-strokes");
  refused("--strokes " + strokes + "/unknown_category.json", "cape");
  refused("--strokes " + strokes + "/dot.json", "stroke 0 is a dot");
  refused("--strokes " + strokes + "/far.json", "passes nowhere near the body");
  refused("--strokes " + strokes + "/missing.json", "missing.json");
  refused("--edit " + skirt.string() + " --move 9:0=0,900", "curve 9 does not exist");
  refused("--edit " + skirt.string() + " --move 0:0=0", "expected CURVE:INDEX=X,Y");
  refused("--edit " + shorts.string() + " --move 0:0=0,900", "not a sketched garment");
}

TEST_F(Cli, UsageErrorsExitNonZero) {
  EXPECT_NE(run("").exitCode, 0);
  EXPECT_NE(run("synth --rig x.toml").exitCode, 0);
  EXPECT_NE(run("frobnicate").exitCode, 0);
}

}  // namespace
}  // namespace scanstation
