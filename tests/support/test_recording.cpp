#include "test_recording.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <stdexcept>

#include "scanstation/rig/rig_toml.hpp"

namespace scanstation::test {
namespace fs = std::filesystem;
namespace {

std::size_t headIndex(const RigDefinition& rig, std::string_view headId) {
  const auto it = std::ranges::find(rig.heads, headId, &Head::id);
  if (it == rig.heads.end()) throw std::invalid_argument("test recording: no head '" + std::string(headId) + "'");
  return std::size_t(it - rig.heads.begin());
}

// Each group at the pace of its slowest camera, as RigDefinition::groupDurationSeconds has it.
std::int64_t framePeriodUs(const RigDefinition& rig, std::size_t group) {
  double fps = 0;
  for (const auto& id : rig.schedule[group]) {
    const double headFps = rig.findHead(id)->camera.fps;
    fps = fps == 0 ? headFps : std::min(fps, headFps);
  }
  return std::llround(1e6 / fps);
}

}  // namespace

const RigDefinition& testRig() {
  static const RigDefinition rig = [] {
    auto loaded = loadRigToml(fs::path(SCANSTATION_SOURCE_DIR) / "config" / "rigs" / "tc2-12-test.toml");
    if (!loaded) throw std::runtime_error("cannot load the test rig: " + loaded.error().message);
    for (Head& head : loaded->heads) {
      CameraModel& camera = head.camera.model;
      const double sx = double(kTestCameraWidth) / camera.width, sy = double(kTestCameraHeight) / camera.height;
      camera.fx *= sx;
      camera.fy *= sy;
      camera.cx = (camera.cx + 0.5) * sx - 0.5;
      camera.cy = (camera.cy + 0.5) * sy - 0.5;
      camera.width = kTestCameraWidth;
      camera.height = kTestCameraHeight;
    }
    if (auto ok = validate(*loaded); !ok) throw std::runtime_error("the scaled test rig is invalid: " + ok.error().message);
    return std::move(*loaded);
  }();
  return rig;
}

GrayImage testFrame(const RigDefinition& rig, std::string_view headId, std::size_t index) {
  const std::size_t h = headIndex(rig, headId);
  const CameraModel& camera = rig.findHead(headId)->camera.model;
  GrayImage image(camera.width, camera.height);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const std::size_t v = std::size_t(x) * (h + 1) + std::size_t(y) * (index + 2) + 37 * h + 11 * index;
      image.at(x, y) = static_cast<std::uint8_t>(v & 0xff);
    }
  }
  return image;
}

int testExposureUs(const RigDefinition& rig, std::string_view headId, std::size_t index) {
  return rig.findHead(headId)->camera.exposureUs + 10 * int(headIndex(rig, headId)) + int(index);
}

std::int64_t testTimestampUs(const RigDefinition& rig, std::string_view headId, std::size_t index) {
  const std::size_t group = rig.groupOf(headId).value_or(0);
  const auto frameCount = std::int64_t(rig.patterns.frameCount());
  std::int64_t start = 0;
  for (std::size_t g = 0; g < group; ++g) start += frameCount * framePeriodUs(rig, g) + kGroupGapUs;
  const auto& members = rig.schedule[group];
  const auto lag = std::int64_t(std::ranges::find(members, headId) - members.begin()) * kHeadLagUs;
  return start + std::int64_t(index) * framePeriodUs(rig, group) + lag;
}

RecordingWriter::FrameInfo testFrameInfo(const RigDefinition& rig, std::string_view headId, std::size_t index) {
  return {std::string(headId), index, testExposureUs(rig, headId, index), testTimestampUs(rig, headId, index)};
}

Status writeTestRecording(const fs::path& folder, const RigDefinition& rig, const RecordingPlan& plan) {
  auto writer = RecordingWriter::create(folder, rig, plan.createdBy);
  if (!writer) return fail(writer.error());
  const auto frameCount = std::size_t(rig.patterns.frameCount());
  for (const Head& head : rig.heads) {
    if (plan.droppedHeads.contains(head.id)) continue;
    for (std::size_t i = 0; i < frameCount; ++i) {
      if (auto ok = writer->addFrame(testFrameInfo(rig, head.id, i), testFrame(rig, head.id, i)); !ok) return ok;
    }
  }
  for (const auto& event : plan.events) writer->addEvent(event);
  if (plan.groundTruth) writer->setGroundTruth(*plan.groundTruth);
  return writer->finish();
}

::testing::AssertionResult failsWith(const Error* error, ErrorCode code, const std::vector<std::string>& parts) {
  if (error == nullptr) return ::testing::AssertionFailure() << "succeeded, expected a " << toString(code) << " error";
  auto mismatch = [&] {
    return ::testing::AssertionFailure() << "got " << toString(error->code) << ": " << error->message << "\n";
  };
  if (error->code != code) return mismatch() << "expected code " << toString(code);
  for (const auto& part : parts) {
    if (error->message.find(part) == std::string::npos) return mismatch() << "the message lacks '" << part << "'";
  }
  return ::testing::AssertionSuccess();
}

TempFolder::TempFolder() {
  static std::atomic<unsigned> counter{0};
  std::random_device random;
  for (;;) {
    path_ = fs::temp_directory_path() / ("scanstation-test-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(counter++) + "-" + std::to_string(random() % 100000));
    if (fs::create_directory(path_)) return;  // throws when the temp folder is unusable
  }
}

TempFolder::~TempFolder() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

bool TempFolder::empty() const { return fs::is_empty(path_); }

}  // namespace scanstation::test
