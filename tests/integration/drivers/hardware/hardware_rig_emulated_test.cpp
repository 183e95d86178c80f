// The hardware rig end to end: the real V4L2, libusb and libgpiod code paths against a booth
// that umockdev emulates, opened by its rig address as the daemon opens it. A full capture
// processes to the same body as the simulated rig's replay of the same recording; an interlock
// opened mid-capture has every lit projector off within 50 ms.
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>

#include "emulated_booth.hpp"
#include "scanstation/body/semantic_body.hpp"
#include "scanstation/body/surface_sections.hpp"
#include "scanstation/drivers/hardware/system_devices.hpp"
#include "scanstation/fusion/scan_processor.hpp"
#include "scanstation/pipeline/capture.hpp"
#include "scanstation/pipeline/rig_address.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace fs = std::filesystem;
namespace {

using namespace std::chrono_literals;
using testing::EmulatedBooth;

const fs::path kWiring = SCANSTATION_SOURCE_DIR "/config/stations/tc2-12-test.toml";
const fs::path kRecording = SCANSTATION_DAEMON_RECORDING;
constexpr Microseconds kSafetyBudget = 50ms;

// The measurements (measurements.json's text) of the body a recording processes to.
Result<std::string> measurementsOf(const fs::path& folder) {
  auto recording = Recording::open(folder);
  if (!recording) return fail(recording.error());
  auto frames = loadCaptures(*recording);
  if (!frames) return fail(frames.error());
  ScanProcessor processor(recording->manifest().rig);
  auto processed = processor.process(*frames);
  if (!processed) return fail(processed.error());
  auto sections = body::cloudSections(processed->cloud);
  if (!sections) return fail(sections.error());
  auto built = body::buildSemanticBody(**sections, {});
  if (!built) return fail(built.error());
  return body::measurementsToJson(built->measurements);
}

class HardwareRigEmulatedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto wiring = loadStationWiring(kWiring);
    ASSERT_TRUE(wiring) << wiring.error().message;
    wiring_ = std::move(*wiring);
    auto recording = Recording::open(kRecording);
    ASSERT_TRUE(recording) << recording.error().message;
    recording_.emplace(std::move(*recording));
    auto booth = EmulatedBooth::create(wiring_, *recording_);
    ASSERT_TRUE(booth) << booth.error().message;
    booth_ = std::move(*booth);
    // As the daemon opens it: by its address, with the real devices.
    auto rig = createRig("hardware:" + kWiring.string(), std::make_shared<SteadyClock>());
    ASSERT_TRUE(rig) << rig.error().message;
    rig_ = std::move(*rig);
  }

  void TearDown() override {
    rig_.reset();  // before the booth: libgpiod and libusb hold the emulated devices
    booth_.reset();
  }

  StationWiring wiring_;
  std::optional<Recording> recording_;
  std::unique_ptr<EmulatedBooth> booth_;
  std::unique_ptr<Rig> rig_;
  test::TempFolder temp_;
};

TEST_F(HardwareRigEmulatedTest, AFullCaptureProcessesToTheSameBodyAsTheSimulatedRigsReplay) {
  CaptureOptions options;
  options.frameTimeout = 2s;  // generous: the emulation shares two cores with the test
  std::size_t groupsDone = 0;
  options.onGroupDone = [&](std::size_t, std::size_t) { ++groupsDone; };
  const auto started = SteadyClock().now();
  auto captured = captureRecording(*rig_, temp_.path() / "hardware", options);
  ASSERT_TRUE(captured) << captured.error().message;
  std::printf("[ measured ] %zu groups captured and written in %.0f ms (the rig's frame rate alone: %.0f ms)\n", groupsDone,
              double((SteadyClock().now() - started).count()) / 1000.0, wiring_.rig.captureDurationSeconds() * 1000.0);
  const std::size_t patterns = wiring_.rig.patterns.frameCount();
  EXPECT_EQ(captured->frames, wiring_.rig.heads.size() * patterns);
  EXPECT_TRUE(captured->headsMissing.empty());
  // One trigger pulse per pattern and group, and every projector dark again.
  EXPECT_EQ(booth_->triggerPulses(), wiring_.rig.schedule.size() * patterns);
  for (const Head& head : wiring_.rig.heads) {
    EXPECT_EQ(booth_->controller(head.id).projector().intensityPerMille, 0) << head.id;
    EXPECT_FALSE(booth_->camera(head.id).streaming()) << head.id;
    EXPECT_EQ(booth_->camera(head.id).negotiatedFormat(), "GREY 320x256") << head.id;
  }
  EXPECT_TRUE(booth_->board().history(wiring_.lines.lampIdle).back().high);
  EXPECT_FALSE(booth_->board().history(wiring_.lines.lampCapturing).back().high);

  // Every frame is the one the recording holds for its head and pattern.
  auto live = Recording::open(temp_.path() / "hardware");
  ASSERT_TRUE(live) << live.error().message;
  for (const HeadRecording& head : recording_->manifest().heads) {
    const HeadRecording* got = live->manifest().findHead(head.headId);
    ASSERT_NE(got, nullptr) << head.headId;
    for (std::size_t f = 0; f < head.frames.size(); ++f)
      ASSERT_EQ(got->frames[f].sha256, head.frames[f].sha256) << head.headId << " frame " << f;
  }

  auto simulated = createRig("sim:" + kRecording.string(), std::make_shared<SteadyClock>());
  ASSERT_TRUE(simulated) << simulated.error().message;
  ASSERT_TRUE(captureRecording(**simulated, temp_.path() / "simulated", options));
  auto fromHardware = measurementsOf(temp_.path() / "hardware");
  ASSERT_TRUE(fromHardware) << fromHardware.error().message;
  auto fromSimulated = measurementsOf(temp_.path() / "simulated");
  ASSERT_TRUE(fromSimulated) << fromSimulated.error().message;
  EXPECT_EQ(*fromHardware, *fromSimulated);
}

TEST_F(HardwareRigEmulatedTest, AnInterlockOpenedMidCaptureHasEveryLitProjectorOffWithin50Ms) {
  ASSERT_TRUE(rig_->open());
  RigConfiguration configuration;
  configuration.frameTimeout = 2s;
  ASSERT_TRUE(rig_->configure(configuration));
  const std::vector<std::string>& group = wiring_.rig.schedule[0];

  // The door opens when the group's first camera has delivered 8 of its 18 frames.
  std::atomic<bool> done{false};
  Result<Microseconds> opened = fail(ErrorCode::InvalidState, "the door never opened");
  std::thread door([&] {
    while (!done && booth_->camera(group[0]).framesDelivered() < 8) std::this_thread::sleep_for(200us);
    if (!done) opened = booth_->board().drive(wiring_.lines.doorInterlock, false);
  });
  auto report = rig_->capture(0, [](Frame&&) -> Status { return {}; });
  const Microseconds returned = SteadyClock().now();
  done = true;
  door.join();
  ASSERT_TRUE(opened) << opened.error().message;
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, ErrorCode::Interlock) << report.error().message;

  Microseconds slowest{0};
  for (const std::string& head : group) {
    const auto history = booth_->controller(head).projectorHistory();
    ASSERT_FALSE(history.empty());
    EXPECT_EQ(history.back().intensityPerMille, 0) << head;
    const auto off = std::ranges::find_if(history, [&](const auto& state) {
      return state.intensityPerMille == 0 && booth_->monotonicOf(head, state.at) >= *opened;
    });
    ASSERT_NE(off, history.end()) << head << "'s projector was not turned off after the door opened";
    slowest = std::max(slowest, booth_->monotonicOf(head, off->at) - *opened);
  }
  for (const Head& head : wiring_.rig.heads) EXPECT_EQ(booth_->controller(head.id).projector().intensityPerMille, 0) << head.id;
  std::printf("[ measured ] door opened: lit projectors off %.1f ms after the edge, capture returned after %.1f ms\n",
              double(slowest.count()) / 1000.0, double((returned - *opened).count()) / 1000.0);
  EXPECT_LE(slowest, kSafetyBudget);
  EXPECT_LE(returned - *opened, kSafetyBudget);
  EXPECT_TRUE(booth_->board().history(wiring_.lines.lampFault).back().high);
  EXPECT_TRUE(rig_->interlockOpen());
}

TEST_F(HardwareRigEmulatedTest, DevicesMapsEveryCameraControllerAndLineToItsHead) {
  ASSERT_TRUE(booth_->board().hold(wiring_.lines.lampFault, "lamp-tester"));
  const DeviceReport report = listDevices(wiring_);
  EXPECT_TRUE(report.missing.empty()) << report.missing.front();
  for (const char* kind : {"camera", "controller"}) {
    std::set<std::string> heads;
    for (const auto& item : report.found)
      if (item.kind == kind) heads.insert(item.headId);
    EXPECT_EQ(heads.size(), wiring_.rig.heads.size()) << kind;
    EXPECT_FALSE(heads.contains("")) << "a " << kind << " that belongs to no head";
  }
  const auto lamp = std::ranges::find(report.found, "gpiochip0/" + wiring_.lines.lampFault, &DeviceReport::Item::name);
  ASSERT_NE(lamp, report.found.end());
  EXPECT_NE(lamp->detail.find("held by lamp-tester"), std::string::npos) << lamp->detail;
  const auto controller = std::ranges::find(report.found, wiring_.rig.heads[0].serial, &DeviceReport::Item::name);
  ASSERT_NE(controller, report.found.end());
  EXPECT_NE(controller->detail.find("256x192, 18 patterns"), std::string::npos) << controller->detail;
}

TEST_F(HardwareRigEmulatedTest, SelfTestPassesEveryHeadAndNamesAControllerFault) {
  rig_.reset();  // this test opens the hardware rig itself, to call its self test
  const auto clock = std::make_shared<SteadyClock>();
  auto rig = HardwareRig::create(wiring_, systemHardwareDevices(clock), clock);
  ASSERT_TRUE(rig->open());
  RigConfiguration configuration;
  configuration.frameTimeout = 2s;
  ASSERT_TRUE(rig->configure(configuration));
  const std::string hot = wiring_.rig.heads[4].id;
  booth_->controller(hot).setTemperature(72.25);
  booth_->controller(hot).setFaults(0x0001);
  auto results = rig->selfTest(2s);
  ASSERT_TRUE(results) << results.error().message;
  ASSERT_EQ(results->size(), wiring_.rig.heads.size());
  for (const HeadSelfTest& t : *results) {
    EXPECT_EQ(t.darkMean, 0) << t.headId << ": the camera sees its projector off";
    EXPECT_GT(t.litMean, t.darkMean) << t.headId;
    EXPECT_GE(t.litGain, HardwareRig::kSelfTestContrast) << t.headId;
    if (t.headId == hot) {
      EXPECT_FALSE(t.passed);
      EXPECT_DOUBLE_EQ(t.temperatureC, 72.25);
      ASSERT_EQ(t.problems.size(), 1u);
      EXPECT_EQ(t.problems[0], "controller reports: over temperature");
    } else {
      EXPECT_TRUE(t.passed) << t.headId << ": " << (t.problems.empty() ? "" : t.problems[0]);
    }
  }
  for (const Head& head : wiring_.rig.heads) EXPECT_EQ(booth_->controller(head.id).projector().intensityPerMille, 0) << head.id;
}

}  // namespace
}  // namespace scanstation
