// The recording format: what the writer writes is what the reader reads, and the reader
// rejects every kind of damage with a message that names the file and the problem.

#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "scanstation/common/files.hpp"
#include "scanstation/io/png_image.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/io/sha256.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace fs = std::filesystem;
namespace {

using nlohmann::json;
using test::failsWith;
using test::PrintTo;
using test::RecordingPlan;
using test::TempFolder;
using test::testRig;

std::vector<std::byte> bytesOf(std::string_view text) {
  const auto bytes = std::as_bytes(std::span(text.data(), text.size()));
  return {bytes.begin(), bytes.end()};
}

std::vector<std::byte> fileBytes(const fs::path& path) { return bytesOf(readFile(path).value()); }

std::vector<PatternFrame> rigPatterns() { return testRig().patterns.frames(); }

std::size_t frameCount() { return std::size_t(testRig().patterns.frameCount()); }

std::string cameraSize() { return std::to_string(test::kTestCameraWidth) + "x" + std::to_string(test::kTestCameraHeight); }

// Where the writer puts frame `index` of `head`: <head>/<NN>-<pattern>.png.
std::string frameFileName(const std::string& head, std::size_t index) {
  return head + "/" + (index < 10 ? "0" : "") + std::to_string(index) + "-" + rigPatterns()[index].name() + ".png";
}

auto eventFields(const RecordedEvent& e) { return std::tie(e.timestampUs, e.kind, e.headId, e.message); }

// Expects that `manifest`, read back from `folder`, says exactly what writeTestRecording wrote.
void expectDescribesPlan(const RecordingManifest& manifest, const fs::path& folder, const RecordingPlan& plan) {
  const RigDefinition& rig = testRig();
  EXPECT_EQ(manifest.createdBy, plan.createdBy);
  EXPECT_EQ(manifest.rig.name, rig.name);
  EXPECT_EQ(manifest.rig.schedule, rig.schedule);
  EXPECT_EQ(manifest.rig.patterns.frames(), rig.patterns.frames());
  ASSERT_EQ(manifest.rig.heads.size(), rig.heads.size());

  std::vector<std::string> expectedHeads, actualHeads;
  for (const Head& head : rig.heads)
    if (!plan.droppedHeads.contains(head.id)) expectedHeads.push_back(head.id);
  for (const HeadRecording& head : manifest.heads) actualHeads.push_back(head.headId);
  ASSERT_EQ(actualHeads, expectedHeads);

  for (const HeadRecording& head : manifest.heads) {
    SCOPED_TRACE(head.headId);
    const Head& rigHead = *rig.findHead(head.headId);
    EXPECT_EQ(head.serial, rigHead.serial);
    EXPECT_EQ(head.width, rigHead.camera.model.width);
    EXPECT_EQ(head.height, rigHead.camera.model.height);
    ASSERT_EQ(head.frames.size(), frameCount());
    for (std::size_t i = 0; i < head.frames.size(); ++i) {
      const FrameRecord& frame = head.frames[i];
      SCOPED_TRACE(frame.file);
      const PatternFrame pattern = rigPatterns()[i];
      EXPECT_EQ(frame.pattern, pattern);
      EXPECT_EQ(frame.file, frameFileName(head.headId, i));
      EXPECT_EQ(frame.exposureUs, test::testExposureUs(rig, head.headId, i));
      EXPECT_EQ(frame.timestampUs, test::testTimestampUs(rig, head.headId, i));
      const auto bytes = fileBytes(folder / frame.file);
      EXPECT_EQ(frame.bytes, bytes.size());
      EXPECT_EQ(frame.sha256, sha256Hex(bytes));
    }
  }

  auto events = plan.events;
  std::ranges::stable_sort(events, {}, &RecordedEvent::timestampUs);
  ASSERT_EQ(manifest.events.size(), events.size());
  for (std::size_t i = 0; i < events.size(); ++i) EXPECT_EQ(eventFields(manifest.events[i]), eventFields(events[i]));

  ASSERT_EQ(manifest.groundTruth.has_value(), plan.groundTruth.has_value());
  if (plan.groundTruth) {
    EXPECT_EQ(manifest.groundTruth->mesh, plan.groundTruth->mesh);
    EXPECT_EQ(manifest.groundTruth->sha256, plan.groundTruth->sha256);
  }
}

void expectPixelsOfPlan(const Recording& recording) {
  for (const HeadRecording& head : recording.manifest().heads) {
    for (std::size_t i = 0; i < head.frames.size(); ++i) {
      auto image = recording.loadFrame(head, i);
      ASSERT_TRUE(image) << image.error().message;
      EXPECT_TRUE(*image == test::testFrame(testRig(), head.headId, i)) << head.frames[i].file << ": pixels differ";
    }
  }
}

// --- writing and reading back ----------------------------------------------------------

class RecordingWriterTest : public ::testing::Test {
 protected:
  fs::path target() const { return temp_.path() / "rec"; }
  RecordingWriter newWriter() {
    auto writer = RecordingWriter::create(target(), testRig(), "writer test");
    EXPECT_TRUE(writer) << writer.error().message;
    return std::move(writer.value());
  }
  // Adds every frame of every head, except the frames `skip` says to leave out.
  static void addFrames(RecordingWriter& writer, const std::function<bool(const Head&, std::size_t)>& skip) {
    for (const Head& head : testRig().heads) {
      for (std::size_t i = 0; i < frameCount(); ++i) {
        if (skip(head, i)) continue;
        ASSERT_TRUE(writer.addFrame(test::testFrameInfo(testRig(), head.id, i), test::testFrame(testRig(), head.id, i)));
      }
    }
  }

  TempFolder temp_;
};

TEST_F(RecordingWriterTest, RoundTripKeepsEveryFieldAndPixel) {
  RecordingPlan plan;
  // Out of order, with a tie whose order the writer must keep.
  plan.events = {{900, "interlock-open", "", "door opened"},
                 {100, "head-disconnected", "left-mid", "usb reset"},
                 {500, "head-fault", "back-low", "lamp 71 C"},
                 {100, "head-reconnected", "left-mid", "back"}};
  plan.groundTruth = GroundTruth{"female-04.obj", std::string(64, 'a')};
  ASSERT_TRUE(test::writeTestRecording(target(), testRig(), plan));

  auto recording = Recording::open(target());
  ASSERT_TRUE(recording) << recording.error().message;
  EXPECT_EQ(recording->folder(), target());
  expectDescribesPlan(recording->manifest(), target(), plan);
  expectPixelsOfPlan(*recording);
  EXPECT_TRUE(recording->verify());
}

TEST_F(RecordingWriterTest, FramesFromTwoThreadsInShuffledOrderGiveTheSameRecording) {
  std::vector<std::pair<std::string, std::size_t>> jobs;
  for (const Head& head : testRig().heads)
    for (std::size_t i = 0; i < frameCount(); ++i) jobs.emplace_back(head.id, i);
  std::ranges::shuffle(jobs, std::mt19937(20240601));

  RecordingWriter writer = newWriter();
  std::vector<Status> results(jobs.size());
  auto work = [&](std::size_t first) {
    for (std::size_t j = first; j < jobs.size(); j += 2) {
      const auto& [id, index] = jobs[j];
      results[j] = writer.addFrame(test::testFrameInfo(testRig(), id, index), test::testFrame(testRig(), id, index));
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  for (const auto& result : results) ASSERT_TRUE(result) << result.error().message;
  ASSERT_TRUE(writer.finish());

  auto recording = Recording::open(target());
  ASSERT_TRUE(recording) << recording.error().message;
  RecordingPlan plan;
  plan.createdBy = "writer test";
  expectDescribesPlan(recording->manifest(), target(), plan);
  expectPixelsOfPlan(*recording);
}

TEST_F(RecordingWriterTest, AHeadWithoutFramesIsLeftOutAsDropped) {
  RecordingPlan plan;
  plan.droppedHeads = {"front-mid", "right-high"};
  ASSERT_TRUE(test::writeTestRecording(target(), testRig(), plan));
  auto recording = Recording::open(target());
  ASSERT_TRUE(recording) << recording.error().message;
  EXPECT_EQ(recording->manifest().findHead("front-mid"), nullptr);
  EXPECT_EQ(recording->manifest().findHead("right-high"), nullptr);
  expectDescribesPlan(recording->manifest(), target(), plan);
  EXPECT_TRUE(recording->verify());
}

TEST_F(RecordingWriterTest, FinishFailsOnAHeadWithSomeFramesAndLeavesNothing) {
  {
    RecordingWriter writer = newWriter();
    addFrames(writer, [](const Head& head, std::size_t i) { return head.id == "left-mid" && (i == 4 || i == 9); });
    EXPECT_TRUE(failsWith(writer.finish(), ErrorCode::InvalidInput,
                          {"left-mid", "16 of 18 frames", "first missing: " + rigPatterns()[4].name()}));
    EXPECT_FALSE(fs::exists(target()));
  }
  EXPECT_TRUE(temp_.empty());
}

TEST_F(RecordingWriterTest, AnAbandonedWriterLeavesNothing) {
  {
    RecordingWriter writer = newWriter();
    addFrames(writer, [](const Head&, std::size_t i) { return i > 2; });
    EXPECT_FALSE(temp_.empty());  // the frames are staged somewhere
    EXPECT_FALSE(fs::exists(target()));
  }
  EXPECT_TRUE(temp_.empty());
}

TEST_F(RecordingWriterTest, RefusesAnExistingFolderAndLeavesItAlone) {
  fs::create_directory(target());
  ASSERT_TRUE(writeFileAtomically(target() / "keep.txt", std::string_view("earlier scan")));
  EXPECT_TRUE(failsWith(RecordingWriter::create(target(), testRig(), "t"), ErrorCode::InvalidInput,
                        {target().string(), "already exists"}));
  EXPECT_EQ(readFile(target() / "keep.txt").value(), "earlier scan");
  EXPECT_EQ(std::distance(fs::directory_iterator(temp_.path()), fs::directory_iterator()), 1);
}

struct BadFrameCase {
  const char* name;
  RecordingWriter::FrameInfo info;
  GrayImage image;
  std::vector<std::string> problem;
};

TEST_F(RecordingWriterTest, AddFrameRejectsWhatTheRigCannotHaveDelivered) {
  const GrayImage good = test::testFrame(testRig(), "front-low", 0);
  const std::vector<BadFrameCase> cases = {
      {"unknown head", {"ghost", 0, 8000, 0}, good, {"'ghost'", "not in the rig"}},
      {"index past the set", {"front-low", frameCount(), 8000, 0}, good, {"front-low", "past the pattern set"}},
      {"wrong size", {"front-low", 0, 8000, 0}, GrayImage(10, 20), {"front-low", "10x20", cameraSize()}},
  };
  RecordingWriter writer = newWriter();
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_TRUE(failsWith(writer.addFrame(c.info, c.image), ErrorCode::InvalidInput, c.problem));
  }
}

// A frame given twice is refused, and the refused one must not replace the first on disk.
TEST_F(RecordingWriterTest, AFrameGivenTwiceKeepsTheFirst) {
  RecordingWriter writer = newWriter();
  addFrames(writer, [](const Head&, std::size_t) { return false; });
  const auto info = test::testFrameInfo(testRig(), "back-mid", 7);
  EXPECT_TRUE(failsWith(writer.addFrame(info, test::testFrame(testRig(), "back-mid", 8)), ErrorCode::InvalidInput,
                        {"back-mid/07-", "written twice"}));
  ASSERT_TRUE(writer.finish());

  auto recording = Recording::open(target());
  ASSERT_TRUE(recording) << recording.error().message;
  EXPECT_TRUE(recording->verify());
  expectPixelsOfPlan(*recording);
}

TEST_F(RecordingWriterTest, AFinishedWriterRefusesMore) {
  RecordingWriter writer = newWriter();
  addFrames(writer, [](const Head&, std::size_t) { return false; });
  ASSERT_TRUE(writer.finish());
  EXPECT_TRUE(failsWith(writer.finish(), ErrorCode::InvalidState, {target().string(), "finished"}));
  const auto info = test::testFrameInfo(testRig(), "front-low", 0);
  EXPECT_TRUE(failsWith(writer.addFrame(info, test::testFrame(testRig(), "front-low", 0)), ErrorCode::InvalidState,
                        {target().string(), "finished"}));
  EXPECT_TRUE(Recording::open(target()));
}

TEST_F(RecordingWriterTest, TheManifestTextParsesBackToTheSameManifest) {
  RecordingPlan plan;
  plan.droppedHeads = {"back-high"};
  plan.events = {{42, "head-fault", "front-low", "lamp \"hot\"\n"}};
  plan.groundTruth = GroundTruth{"body.obj", std::string(64, '0')};
  ASSERT_TRUE(test::writeTestRecording(target(), testRig(), plan));
  const std::string text = readFile(target() / "manifest.json").value();
  auto parsed = parseManifest(text, "manifest.json");
  ASSERT_TRUE(parsed) << parsed.error().message;
  expectDescribesPlan(*parsed, target(), plan);
  EXPECT_EQ(manifestToJsonText(*parsed), text);
}

TEST(ManifestTextTest, ADocumentThatIsNotAnObjectIsRejectedNamingTheSource) {
  EXPECT_TRUE(failsWith(parseManifest("[1, 2]", "scan-7/manifest.json"), ErrorCode::InvalidInput,
                        {"scan-7/manifest.json", "must be an object"}));
}

// --- damaged recordings ------------------------------------------------------------------

// Each test damages its own copy of one pristine recording, written once per process.
class DamagedRecordingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pristine_ = new TempFolder;
    auto written = test::writeTestRecording(pristine_->path() / "rec", testRig());
    ASSERT_TRUE(written) << written.error().message;
  }
  static void TearDownTestSuite() {
    delete pristine_;
    pristine_ = nullptr;
  }
  void SetUp() override { fs::copy(pristine_->path() / "rec", folder(), fs::copy_options::recursive); }

  fs::path folder() const { return temp_.path() / "rec"; }
  fs::path manifestPath() const { return folder() / "manifest.json"; }
  // The file of frame `index` of the recording's first head.
  static std::string frameFile(std::size_t index) { return frameFileName(testRig().heads.front().id, index); }

  static inline TempFolder* pristine_ = nullptr;
  TempFolder temp_;
};

void editManifest(const fs::path& folder, const std::function<void(json&)>& edit) {
  json manifest = json::parse(readFile(folder / "manifest.json").value());
  edit(manifest);
  ASSERT_TRUE(writeFileAtomically(folder / "manifest.json", manifest.dump(1)));
}

void writeManifestText(const fs::path& folder, std::string_view text) {
  ASSERT_TRUE(writeFileAtomically(folder / "manifest.json", text));
}

// Replaces a frame's file, and (when `fixManifest`) its size and checksum in the manifest.
void replaceFrame(const fs::path& folder, std::size_t index, const std::vector<std::byte>& bytes, bool fixManifest) {
  json manifest = json::parse(readFile(folder / "manifest.json").value());
  json& frame = manifest["heads"][0]["frames"][index];
  ASSERT_TRUE(writeFile(folder / frame["file"].get<std::string>(), bytes));
  if (!fixManifest) return;
  frame["bytes"] = bytes.size();
  frame["sha256"] = sha256Hex(bytes);
  ASSERT_TRUE(writeFileAtomically(folder / "manifest.json", manifest.dump(1)));
}

TEST_F(DamagedRecordingTest, TheUndamagedCopyOpensAndVerifies) {
  auto recording = Recording::open(folder());
  ASSERT_TRUE(recording) << recording.error().message;
  EXPECT_TRUE(recording->verify());
}

TEST_F(DamagedRecordingTest, AMissingFolderIsNotFound) {
  EXPECT_TRUE(failsWith(Recording::open(temp_.path() / "nope"), ErrorCode::NotFound, {"nope", "not a recording folder"}));
}

// Damage that open() already sees: every frame file's presence and size are checked there.
struct OpenDamage {
  const char* name;
  std::function<void(const fs::path& frame)> damage;
  ErrorCode code;
  std::string problem;
};

class FrameFileDamageTest : public DamagedRecordingTest, public ::testing::WithParamInterface<OpenDamage> {};

TEST_P(FrameFileDamageTest, OpenFailsNamingTheFile) {
  const fs::path frame = folder() / frameFile(5);
  GetParam().damage(frame);
  EXPECT_TRUE(failsWith(Recording::open(folder()), GetParam().code, {frame.string(), GetParam().problem}));
}

INSTANTIATE_TEST_SUITE_P(
    Recording, FrameFileDamageTest,
    ::testing::Values(
        OpenDamage{"Missing", [](const fs::path& f) { fs::remove(f); }, ErrorCode::NotFound, "frame file is missing"},
        OpenDamage{"Truncated", [](const fs::path& f) { fs::resize_file(f, fs::file_size(f) / 2); }, ErrorCode::Corrupt,
                   "truncated"},
        OpenDamage{"Longer",
                   [](const fs::path& f) {
                     auto bytes = fileBytes(f);
                     bytes.resize(bytes.size() + 3);
                     ASSERT_TRUE(writeFile(f, bytes));
                   },
                   ErrorCode::Corrupt, "the manifest says"}),
    test::CaseName());

// Damage only loading the frame can see: open() succeeds, loadFrame() and verify() fail.
struct LoadDamage {
  const char* name;
  std::function<std::vector<std::byte>(const std::vector<std::byte>& original)> replacement;
  bool fixManifest;
  std::string problem;
};

class FrameContentDamageTest : public DamagedRecordingTest, public ::testing::WithParamInterface<LoadDamage> {};

TEST_P(FrameContentDamageTest, LoadAndVerifyFailNamingTheFile) {
  constexpr std::size_t kIndex = 7;
  replaceFrame(folder(), kIndex, GetParam().replacement(fileBytes(folder() / frameFile(kIndex))), GetParam().fixManifest);
  auto recording = Recording::open(folder());
  ASSERT_TRUE(recording) << recording.error().message;
  const std::string file = (folder() / frameFile(kIndex)).string();
  const HeadRecording& head = recording->manifest().heads.front();
  EXPECT_TRUE(failsWith(recording->loadFrame(head, kIndex), ErrorCode::Corrupt, {file, GetParam().problem}));
  EXPECT_TRUE(failsWith(recording->verify(), ErrorCode::Corrupt, {file, GetParam().problem}));
  EXPECT_TRUE(recording->loadFrame(head, kIndex - 1));  // its neighbours are fine
}

INSTANTIATE_TEST_SUITE_P(
    Recording, FrameContentDamageTest,
    ::testing::Values(LoadDamage{"GarbageOfTheSameLength",
                                 [](const std::vector<std::byte>& original) {
                                   std::vector<std::byte> garbage(original.size());
                                   for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = std::byte(i * 7 + 1);
                                   return garbage;
                                 },
                                 false, "checksum mismatch"},
                      LoadDamage{"ImageOfAnotherSize",
                                 [](const std::vector<std::byte>&) { return encodePng(GrayImage(100, 80, 9)).value(); },
                                 true, "image is 100x80"},
                      LoadDamage{"NotAPng", [](const std::vector<std::byte>&) { return bytesOf("just text, not an image"); },
                                 true, "not a PNG"}),
    test::CaseName());

// Damage to the manifest: open() fails, naming manifest.json and what is wrong in it.
struct ManifestDamage {
  const char* name;
  std::function<void(const fs::path& folder)> damage;
  ErrorCode code;
  std::vector<std::string> problem;
};

class ManifestDamageTest : public DamagedRecordingTest, public ::testing::WithParamInterface<ManifestDamage> {};

TEST_P(ManifestDamageTest, OpenFailsNamingTheManifestAndTheProblem) {
  GetParam().damage(folder());
  auto parts = GetParam().problem;
  parts.push_back(manifestPath().string());
  EXPECT_TRUE(failsWith(Recording::open(folder()), GetParam().code, parts));
}

std::function<void(const fs::path&)> edited(std::function<void(json&)> edit) {
  return [edit = std::move(edit)](const fs::path& folder) { editManifest(folder, edit); };
}

INSTANTIATE_TEST_SUITE_P(
    Recording, ManifestDamageTest,
    ::testing::Values(
        ManifestDamage{"UnknownVersion", edited([](json& m) { m["version"] = 2; }), ErrorCode::Unsupported,
                       {"version: 2 is not supported"}},
        ManifestDamage{"WrongFormat", edited([](json& m) { m["format"] = "scanstation-mesh"; }), ErrorCode::InvalidInput,
                       {"format", "'scanstation-mesh'"}},
        ManifestDamage{"MalformedJson",
                       [](const fs::path& folder) {
                         const std::string text = readFile(folder / "manifest.json").value();
                         writeManifestText(folder, std::string_view(text).substr(0, text.size() / 2));
                       },
                       ErrorCode::InvalidInput, {"malformed JSON"}},
        ManifestDamage{"EmptyFile", [](const fs::path& folder) { writeManifestText(folder, ""); }, ErrorCode::InvalidInput,
                       {"malformed JSON", "empty"}},
        ManifestDamage{"Missing", [](const fs::path& folder) { fs::remove(folder / "manifest.json"); }, ErrorCode::NotFound,
                       {"no such file"}},
        ManifestDamage{"MissingField", edited([](json& m) { m["heads"][0]["frames"][3].erase("sha256"); }),
                       ErrorCode::InvalidInput, {"heads[0].frames[3].sha256: missing"}},
        ManifestDamage{"BadChecksumText", edited([](json& m) { m["heads"][0]["frames"][3]["sha256"] = "ABC"; }),
                       ErrorCode::InvalidInput, {"heads[0].frames[3].sha256", "hex"}},
        ManifestDamage{"PatternsOutOfOrder",
                       edited([](json& m) { std::swap(m["heads"][0]["frames"][2], m["heads"][0]["frames"][3]); }),
                       ErrorCode::InvalidInput, {"heads[0].frames[2].pattern", "'gray0-inv'", "'gray0'"}},
        ManifestDamage{"AFrameMissing", edited([](json& m) { m["heads"][1]["frames"].erase(17); }), ErrorCode::InvalidInput,
                       {"heads[1].frames", "has 17 frames"}},
        ManifestDamage{"TimeGoesBack", edited([](json& m) { m["heads"][0]["frames"][5]["timestamp_us"] = 0; }),
                       ErrorCode::InvalidInput, {"heads[0].frames[5].timestamp_us", "back in time"}},
        ManifestDamage{"PathEscapesTheFolder", edited([](json& m) { m["heads"][0]["frames"][0]["file"] = "../x.png"; }),
                       ErrorCode::InvalidInput, {"heads[0].frames[0].file", "'../x.png'"}},
        ManifestDamage{"AbsolutePath", edited([](json& m) { m["heads"][0]["frames"][0]["file"] = "/etc/passwd"; }),
                       ErrorCode::InvalidInput, {"heads[0].frames[0].file", "'/etc/passwd'"}},
        ManifestDamage{"HeadNotInTheRig", edited([](json& m) { m["heads"][2]["id"] = "ghost"; }), ErrorCode::InvalidInput,
                       {"heads[2].id", "'ghost'", "not in the rig"}},
        ManifestDamage{"HeadTwice", edited([](json& m) { m["heads"][1] = m["heads"][0]; }), ErrorCode::InvalidInput,
                       {"heads[1].id", "appears twice"}},
        ManifestDamage{"HeadOfAnotherSize", edited([](json& m) { m["heads"][0]["width"] = 640; }), ErrorCode::InvalidInput,
                       {"heads[0]", "640x" + std::to_string(test::kTestCameraHeight), cameraSize()}}),
    test::CaseName());

// --- SHA-256 ------------------------------------------------------------------------------

TEST(Sha256Test, MatchesTheStandardsTestVectors) {
  // FIPS 180-2, appendix B.1 and the empty message.
  EXPECT_EQ(sha256Hex(bytesOf("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex({}), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

// --- PNG ---------------------------------------------------------------------------------

TEST(PngImageTest, RoundTripIsExactAndDeterministic) {
  const GrayImage image = test::testFrame(testRig(), "left-high", 11);
  auto png = encodePng(image);
  ASSERT_TRUE(png) << png.error().message;
  EXPECT_EQ(encodePng(image).value(), *png);
  auto decoded = decodePng(*png, "frame.png");
  ASSERT_TRUE(decoded) << decoded.error().message;
  EXPECT_TRUE(*decoded == image);
}

TEST(PngImageTest, EncodeRejectsAnInconsistentImage) {
  GrayImage image(4, 4);
  image.pixels.pop_back();
  EXPECT_TRUE(failsWith(encodePng(image), ErrorCode::InvalidInput, {"4x4", "15 pixels"}));
  EXPECT_TRUE(failsWith(encodePng(GrayImage()), ErrorCode::InvalidInput, {"0x0"}));
}

// A PNG in another pixel format, written with libpng itself.
std::vector<std::byte> pngInFormat(png_uint_32 format) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = 8;
  png.height = 6;
  png.format = format;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(png), 0x5a);
  png_alloc_size_t size = 0;
  EXPECT_TRUE(png_image_write_to_memory(&png, nullptr, &size, 0, pixels.data(), 0, nullptr));
  std::vector<std::byte> out(size);
  EXPECT_TRUE(png_image_write_to_memory(&png, out.data(), &size, 0, pixels.data(), 0, nullptr));
  png_image_free(&png);
  return out;
}

std::vector<std::byte> validPng() { return encodePng(test::testFrame(testRig(), "front-low", 3)).value(); }

struct PngRejection {
  const char* name;
  std::function<std::vector<std::byte>()> bytes;
  ErrorCode code;
  std::string problem;
};

class PngRejectionTest : public ::testing::TestWithParam<PngRejection> {};

TEST_P(PngRejectionTest, DecodeRejectsNamingTheSource) {
  EXPECT_TRUE(failsWith(decodePng(GetParam().bytes(), "head-3/frame.png"), GetParam().code,
                        {"head-3/frame.png", GetParam().problem}));
}

INSTANTIATE_TEST_SUITE_P(
    Png, PngRejectionTest,
    ::testing::Values(PngRejection{"Empty", [] { return std::vector<std::byte>(); }, ErrorCode::Corrupt, "not a PNG"},
                      PngRejection{"NotAPng", [] { return bytesOf("GIF89a and more bytes"); }, ErrorCode::Corrupt, "not a PNG"},
                      PngRejection{"TruncatedHeader",
                                   [] {
                                     auto png = validPng();
                                     png.resize(20);  // the signature and part of IHDR
                                     return png;
                                   },
                                   ErrorCode::Corrupt, "unreadable PNG header"},
                      PngRejection{"TruncatedData",
                                   [] {
                                     auto png = validPng();
                                     png.resize(png.size() * 3 / 5);
                                     return png;
                                   },
                                   ErrorCode::Corrupt,
                                   "truncated or corrupt PNG data"},
                      PngRejection{"Rgb", [] { return pngInFormat(PNG_FORMAT_RGB); }, ErrorCode::InvalidInput,
                                   "not 8-bit grayscale"},
                      PngRejection{"GrayWithAlpha", [] { return pngInFormat(PNG_FORMAT_GA); }, ErrorCode::InvalidInput,
                                   "not 8-bit grayscale"},
                      PngRejection{"SixteenBitGray", [] { return pngInFormat(PNG_FORMAT_LINEAR_Y); },
                                   ErrorCode::InvalidInput, "not 8-bit grayscale"}),
    test::CaseName());

}  // namespace
}  // namespace scanstation
