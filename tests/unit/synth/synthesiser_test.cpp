#include <gtest/gtest.h>

#include <filesystem>

#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/rig/rig_toml.hpp"
#include "scanstation/simulators/scan_synthesiser.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = SCANSTATION_SOURCE_DIR;

class Synthesiser : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = std::make_unique<RigDefinition>(loadRigToml(kSource / "config/rigs/tc2-12-test.toml").value());
    body_ = std::make_unique<TriangleMesh>(readObj(kSource / "tests/data/bodies/mh_female_average/body.obj").value());
    scene_ = std::make_unique<SynthScene>(SynthScene::create(*body_, 700).value());
  }
  static void TearDownTestSuite() {
    scene_.reset();
    body_.reset();
    rig_.reset();
  }
  void TearDown() override {
    for (const auto& f : folders_) fs::remove_all(f);
  }

  Result<Recording> render(const SynthOptions& options) {
    const fs::path folder = fs::temp_directory_path() /
                            ("scanstation-synth-" + std::to_string(::getpid()) + "-" + std::to_string(folders_.size()));
    fs::remove_all(folder);
    folders_.push_back(folder);
    auto writer = RecordingWriter::create(folder, *rig_, "synthesiser_test");
    if (!writer) return fail(writer.error());
    auto report = ScanSynthesiser(*scene_, options).render(*rig_, *writer);
    if (!report) return fail(report.error());
    if (auto ok = writer->finish(); !ok) return fail(ok.error());
    return Recording::open(folder);
  }

  // Pixels of a head's frames that the white frame lifts well above the black one.
  static std::size_t brightPixels(const Recording& recording, const std::string& head) {
    const HeadRecording& h = *recording.manifest().findHead(head);
    const GrayImage white = recording.loadFrame(h, 0).value(), black = recording.loadFrame(h, 1).value();
    std::size_t n = 0;
    for (std::size_t i = 0; i < white.pixels.size(); ++i) n += white.pixels[i] > black.pixels[i] + 20;
    return n;
  }

  static std::unique_ptr<RigDefinition> rig_;
  static std::unique_ptr<TriangleMesh> body_;
  static std::unique_ptr<SynthScene> scene_;
  std::vector<fs::path> folders_;
};

std::unique_ptr<RigDefinition> Synthesiser::rig_;
std::unique_ptr<TriangleMesh> Synthesiser::body_;
std::unique_ptr<SynthScene> Synthesiser::scene_;

std::vector<std::string> checksums(const Recording& recording) {
  std::vector<std::string> out;
  for (const auto& head : recording.manifest().heads)
    for (const auto& frame : head.frames) out.push_back(frame.sha256);
  return out;
}

TEST_F(Synthesiser, TheSameSeedGivesTheSameRecordingWhateverTheThreads) {
  SynthOptions one;
  one.seed = 7;
  one.threads = 1;
  SynthOptions two = one;
  two.threads = 2;
  auto a = render(one);
  auto b = render(two);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(checksums(*a), checksums(*b));
  ASSERT_TRUE(a->verify());

  SynthOptions other = one;
  other.seed = 8;
  auto c = render(other);
  ASSERT_TRUE(c);
  EXPECT_NE(checksums(*a), checksums(*c));
}

TEST_F(Synthesiser, EveryHeadSeesTheBodyAndFramesFollowTheSchedule) {
  auto recording = render(SynthOptions{});
  ASSERT_TRUE(recording) << recording.error().message;
  const auto& m = recording->manifest();
  ASSERT_EQ(m.heads.size(), rig_->heads.size());
  for (const auto& head : m.heads) {
    EXPECT_GT(brightPixels(*recording, head.headId), 1000u) << head.headId;
    const std::size_t group = rig_->groupOf(head.headId).value();
    double groupStart = 0;
    for (std::size_t g = 0; g < group; ++g) groupStart += rig_->groupDurationSeconds(g);
    EXPECT_NEAR(double(head.frames.front().timestampUs), groupStart * 1e6, 1.0) << head.headId;
    const double span = double(head.frames.back().timestampUs - head.frames.front().timestampUs) / 1e6;
    EXPECT_NEAR(span, rig_->groupDurationSeconds(group) * double(head.frames.size() - 1) / double(head.frames.size()), 1e-5);
  }
}

TEST_F(Synthesiser, ADroppedHeadDeliversNothingAndItsProjectorStaysOff) {
  SynthOptions options;
  options.droppedHeads = {"front-mid"};
  auto dropped = render(options);
  ASSERT_TRUE(dropped) << dropped.error().message;
  EXPECT_EQ(dropped->manifest().findHead("front-mid"), nullptr);
  EXPECT_EQ(dropped->manifest().heads.size(), rig_->heads.size() - 1);
  // back-mid fires with front-mid; light from the front projector spills onto the platform
  // and the body's sides that back-mid sees, so without it back-mid sees less light.
  auto full = render(SynthOptions{});
  ASSERT_TRUE(full);
  EXPECT_LE(brightPixels(*dropped, "back-mid"), brightPixels(*full, "back-mid"));
}

TEST_F(Synthesiser, DarkUnderwearAndHairLoseReturns) {
  SynthOptions band;
  band.darkBand = true;
  auto withBand = render(band);
  auto without = render(SynthOptions{});
  ASSERT_TRUE(withBand && without);
  for (const char* head : {"front-low", "front-mid", "back-mid"})
    EXPECT_LT(double(brightPixels(*withBand, head)), double(brightPixels(*without, head)) * 0.95) << head;
}

TEST_F(Synthesiser, RejectsUnknownDroppedHeadAndABodyOutsideTheVolume) {
  SynthOptions options;
  options.droppedHeads = {"no-such-head"};
  auto r = render(options);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no-such-head"), std::string::npos);

  TriangleMesh giant = *body_;
  for (auto& v : giant.vertices) v *= 1.5f;
  auto scene = SynthScene::create(giant, 700).value();
  auto writer = RecordingWriter::create(fs::temp_directory_path() / "scanstation-synth-giant", *rig_, "test").value();
  auto report = ScanSynthesiser(scene, SynthOptions{}).render(*rig_, writer);
  ASSERT_FALSE(report);
  EXPECT_NE(report.error().message.find("does not fit"), std::string::npos);
}

TEST(SynthScene, RejectsAnEmptyOrBrokenMesh) {
  EXPECT_FALSE(SynthScene::create(TriangleMesh{}, 700));
  TriangleMesh broken;
  broken.vertices = {{0, 0, 0}, {1, 0, 0}};
  broken.triangles = {{0, 1, 2}};
  auto r = SynthScene::create(broken, 700);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("vertex 2"), std::string::npos);
}

}  // namespace
}  // namespace scanstation
