// The hardware rig's logic against an in-memory booth on a fake clock: the capture schedule
// with projector patterns and camera frames in step, the safety lines (every projector off
// within 50 ms, measured on the clock), hotplug, faults and the self test.
#include <gtest/gtest.h>

#include <algorithm>

#include "fake_booth.hpp"
#include "scanstation/drivers/recording/recording_rig.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace {

using testing::FakeBooth;
using namespace std::chrono_literals;

constexpr Microseconds kSafetyBudget = 50ms;

StationWiring testWiring() {
  auto wiring = loadStationWiring(SCANSTATION_SOURCE_DIR "/config/stations/tc2-12-test.toml");
  EXPECT_TRUE(wiring) << wiring.error().message;
  return *wiring;
}

class HardwareRigTest : public ::testing::Test {
 protected:
  HardwareRigTest()
      : wiring_(testWiring()),
        clock_(std::make_shared<FakeClock>()),
        booth_(std::make_shared<FakeBooth>(wiring_, clock_)),
        rig_(HardwareRig::create(wiring_, booth_, clock_)) {
    rig_->setEventHandler([this](const RigEvent& event) {
      std::lock_guard lock(eventsMutex_);
      events_.push_back(event);
    });
  }

  void openAndConfigure() {
    ASSERT_TRUE(rig_->open()) << "open";
    auto ok = rig_->configure({});
    ASSERT_TRUE(ok) << ok.error().message;
  }

  Result<CaptureReport> capture(std::size_t group) {
    return rig_->capture(group, [this](Frame&& frame) -> Status {
      frames_.push_back(std::move(frame));
      return {};
    });
  }

  const std::vector<std::string>& group(std::size_t g) const { return wiring_.rig.schedule[g]; }
  std::string serialOf(const std::string& head) const { return wiring_.rig.findHead(head)->serial; }
  std::string cameraOf(const std::string& head) const { return wiring_.findHead(head)->camera; }

  std::vector<RigEvent> eventsOf(RigEventKind kind) {
    std::lock_guard lock(eventsMutex_);
    std::vector<RigEvent> found;
    std::ranges::copy_if(events_, std::back_inserter(found), [&](const RigEvent& e) { return e.kind == kind; });
    return found;
  }

  bool allProjectorsOff() {
    auto lock = booth_->lock();
    for (const Head& head : wiring_.rig.heads)
      if (booth_->controller(head.serial).intensity != 0) return false;
    return true;
  }

  // How long after `since` each head's projector was turned off, the slowest of `heads`.
  Microseconds slowestOffAfter(Microseconds since, const std::vector<std::string>& heads) {
    auto lock = booth_->lock();
    Microseconds slowest{0};
    for (const auto& id : heads) {
      const auto& log = booth_->controller(serialOf(id)).intensities;
      const auto off = std::ranges::find_if(log, [&](const auto& entry) { return entry.first >= since && entry.second == 0; });
      EXPECT_NE(off, log.end()) << id << "'s projector was never turned off";
      if (off != log.end()) slowest = std::max(slowest, off->first - since);
    }
    return slowest;
  }

  StationWiring wiring_;
  std::shared_ptr<FakeClock> clock_;
  std::shared_ptr<FakeBooth> booth_;
  std::unique_ptr<HardwareRig> rig_;
  std::vector<Frame> frames_;
  std::mutex eventsMutex_;
  std::vector<RigEvent> events_;
};

TEST_F(HardwareRigTest, CapturesEachGroupWithEveryFrameShowingItsOwnPattern) {
  openAndConfigure();
  const auto patterns = wiring_.rig.patterns.frames();
  for (std::size_t g = 0; g < wiring_.rig.schedule.size(); ++g) {
    frames_.clear();
    const std::size_t triggersBefore = booth_->triggers().size();
    auto report = capture(g);
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_EQ(report->headsCaptured, group(g));
    ASSERT_EQ(frames_.size(), group(g).size() * patterns.size());
    // One trigger per pattern, no faster than the cameras' frame rate.
    ASSERT_EQ(booth_->triggers().size() - triggersBefore, patterns.size());
    for (std::size_t t = triggersBefore + 1; t < booth_->triggers().size(); ++t)
      EXPECT_GE(booth_->triggers()[t] - booth_->triggers()[t - 1], Microseconds(std::int64_t(1e6 / 90)));
    for (const Frame& frame : frames_) {
      // Each camera saw its own projector lit with the frame's pattern: the two stayed in step.
      EXPECT_EQ(frame.image.at(10, 10), FakeBooth::greyOf(int(frame.index), 1000)) << frame.headId << " frame " << frame.index;
      EXPECT_EQ(frame.pattern, patterns[frame.index]);
      EXPECT_EQ(frame.exposureUs, wiring_.rig.findHead(frame.headId)->camera.exposureUs);
    }
    EXPECT_TRUE(std::ranges::is_sorted(frames_, {}, [](const Frame& f) { return f.timestamp; }));
    EXPECT_TRUE(allProjectorsOff());
  }
  EXPECT_EQ(booth_->lamps().back(), Lamp::Idle);
  EXPECT_NE(std::ranges::find(booth_->lamps(), Lamp::Capturing), booth_->lamps().end());
  EXPECT_TRUE(eventsOf(RigEventKind::InterlockOpened).empty());
}

TEST_F(HardwareRigTest, FrameTimestampsAreTheDriversFromTheStartOfTheScan) {
  openAndConfigure();
  const auto start = clock_->now();
  ASSERT_TRUE(capture(0));
  // The fake driver stamps a frame at its trigger plus the exposure.
  const auto exposure = Microseconds(wiring_.rig.findHead(group(0)[0])->camera.exposureUs);
  EXPECT_EQ(frames_.front().timestamp, booth_->triggers().front() + exposure - start);
}

class SafetyLineTest : public HardwareRigTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(SafetyLineTest, OpeningMidCaptureTurnsEveryProjectorOffWithin50Ms) {
  openAndConfigure();
  const auto opensAt = clock_->now() + 100ms;  // about half way through the group's 18 frames
  booth_->safetyEdge(opensAt, GetParam(), true);
  auto report = capture(0);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, ErrorCode::Interlock) << report.error().message;
  EXPECT_NE(report.error().message.find(GetParam()), std::string::npos) << report.error().message;
  EXPECT_FALSE(frames_.empty());
  EXPECT_LT(frames_.size(), group(0).size() * wiring_.rig.patterns.frameCount());
  const auto latency = slowestOffAfter(opensAt, group(0));
  EXPECT_LE(latency, kSafetyBudget);
  std::printf("[ measured ] %s opened: every projector off %.1f ms after the edge\n", GetParam().c_str(),
              double(latency.count()) / 1000.0);
  EXPECT_TRUE(allProjectorsOff());
  ASSERT_EQ(eventsOf(RigEventKind::InterlockOpened).size(), 1u);
  EXPECT_EQ(booth_->lamps().back(), Lamp::Fault);
  // With the line still open, the next capture is refused before anything lights.
  const auto lit = [&] {
    auto lock = booth_->lock();
    return booth_->controller(serialOf(group(1)[0])).intensities.size();
  };
  const auto before = lit();
  EXPECT_EQ(capture(1).error().code, ErrorCode::Interlock);
  EXPECT_EQ(lit(), before);
  // Closed again, the station captures again.
  booth_->safetyEdge(clock_->now(), GetParam(), false);
  ASSERT_TRUE(rig_->heads());
  EXPECT_EQ(eventsOf(RigEventKind::InterlockClosed).size(), 1u);
  auto again = capture(1);
  EXPECT_TRUE(again) << again.error().message;
}

INSTANTIATE_TEST_SUITE_P(DoorAndEmergencyStop, SafetyLineTest, ::testing::Values("DOOR_INTERLOCK", "EMERGENCY_STOP"));

TEST_F(HardwareRigTest, OpeningWhileWaitingForTheNextTriggerIsCaughtAsFast) {
  openAndConfigure();
  // Just after a trigger: the rig is between frames, waiting out the camera's frame period.
  ASSERT_TRUE(capture(0));
  const auto opensAt = clock_->now() + 5ms + 300us;
  booth_->safetyEdge(opensAt, "DOOR_INTERLOCK", true);
  EXPECT_EQ(capture(1).error().code, ErrorCode::Interlock);
  EXPECT_LE(slowestOffAfter(opensAt, group(1)), kSafetyBudget);
}

TEST_F(HardwareRigTest, OpeningWhileACameraIsLateIsCaughtWithoutWaitingForIt) {
  openAndConfigure();
  {
    auto lock = booth_->lock();
    booth_->camera(cameraOf(group(0)[0])).loseFrame = 3;
  }
  // Well inside the half second the rig would wait for the lost frame.
  const auto opensAt = clock_->now() + 80ms;
  booth_->safetyEdge(opensAt, "DOOR_INTERLOCK", true);
  auto report = capture(0);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, ErrorCode::Interlock) << report.error().message;
  EXPECT_LE(slowestOffAfter(opensAt, group(0)), kSafetyBudget);
  EXPECT_LE(clock_->now() - opensAt, kSafetyBudget);
}

TEST_F(HardwareRigTest, AnInterlockOpenAtOpenIsReportedAndRefusesCapture) {
  booth_->safetyEdge(Microseconds::zero(), "DOOR_INTERLOCK", true);
  openAndConfigure();
  EXPECT_TRUE(rig_->interlockOpen());
  EXPECT_EQ(capture(0).error().code, ErrorCode::Interlock);
  EXPECT_TRUE(booth_->triggers().empty());
}

TEST_F(HardwareRigTest, ALostFrameTimesOutNamingTheHeadAndWhatItsStrobeSaw) {
  openAndConfigure();
  const std::string head = group(0)[1];
  {
    auto lock = booth_->lock();
    booth_->camera(cameraOf(head)).loseFrame = 3;
  }
  auto report = capture(0);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, ErrorCode::Timeout);
  EXPECT_NE(report.error().message.find("head " + head), std::string::npos) << report.error().message;
  // No strobe event comes from the fake board: the message points at the trigger cable.
  EXPECT_NE(report.error().message.find("never exposed"), std::string::npos) << report.error().message;
  EXPECT_EQ(eventsOf(RigEventKind::HeadTimeout).size(), 1u);
  EXPECT_TRUE(allProjectorsOff());
}

TEST_F(HardwareRigTest, ACameraUnpluggedMidCaptureIsReportedAndBackOnceReplugged) {
  openAndConfigure();
  const std::string head = group(0)[0];
  {
    auto lock = booth_->lock();
    booth_->camera(cameraOf(head)).unplugAtFrame = 5;
  }
  auto report = capture(0);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, ErrorCode::Disconnected) << report.error().message;
  ASSERT_EQ(eventsOf(RigEventKind::HeadDisconnected).size(), 1u);
  EXPECT_EQ(eventsOf(RigEventKind::HeadDisconnected)[0].headId, head);
  EXPECT_TRUE(allProjectorsOff());
  // The group fires without it.
  frames_.clear();
  auto without = capture(0);
  ASSERT_TRUE(without) << without.error().message;
  EXPECT_EQ(without->headsMissing, std::vector<std::string>{head});
  // Plugged in again, it is found at the next look and captures again: nothing restarted.
  {
    auto lock = booth_->lock();
    booth_->camera(cameraOf(head)).present = true;
    booth_->camera(cameraOf(head)).unplugAtFrame.reset();
  }
  auto heads = rig_->heads();
  ASSERT_TRUE(heads);
  EXPECT_TRUE(std::ranges::find(*heads, head, &HeadInfo::id)->connected);
  ASSERT_EQ(eventsOf(RigEventKind::HeadReconnected).size(), 1u);
  auto with = capture(0);
  ASSERT_TRUE(with) << with.error().message;
  EXPECT_TRUE(with->headsMissing.empty());
}

TEST_F(HardwareRigTest, AControllerThatLeavesTheBusIsReportedAndBackWhenItReturns) {
  openAndConfigure();
  const std::string head = group(2)[0];
  booth_->plugController(serialOf(head), false);
  // The bus's report is handled on the controlling thread, at the next look at the rig.
  EXPECT_TRUE(eventsOf(RigEventKind::HeadDisconnected).empty());
  auto heads = rig_->heads();
  ASSERT_TRUE(heads);
  ASSERT_EQ(eventsOf(RigEventKind::HeadDisconnected).size(), 1u);
  const auto& info = *std::ranges::find(*heads, head, &HeadInfo::id);
  EXPECT_FALSE(info.connected);
  EXPECT_NE(info.status.find("not on the USB bus"), std::string::npos) << info.status;
  auto without = capture(2);
  ASSERT_TRUE(without) << without.error().message;
  EXPECT_EQ(without->headsMissing, std::vector<std::string>{head});
  booth_->plugController(serialOf(head), true);
  ASSERT_TRUE(rig_->heads());  // as the station's status does; a capture takes it up after that
  auto with = capture(2);
  ASSERT_TRUE(with) << with.error().message;
  EXPECT_EQ(with->headsCaptured, group(2));
  EXPECT_EQ(eventsOf(RigEventKind::HeadReconnected).size(), 1u);
}

TEST_F(HardwareRigTest, AHeadThatCameOrWentBetweenScansIsReportedAtTheNextOpen) {
  ASSERT_TRUE(rig_->open());
  rig_->close();
  const std::string head = "back-mid";
  {
    auto lock = booth_->lock();
    booth_->camera(cameraOf(head)).present = false;
  }
  ASSERT_TRUE(rig_->open());
  ASSERT_EQ(eventsOf(RigEventKind::HeadDisconnected).size(), 1u);
  EXPECT_EQ(eventsOf(RigEventKind::HeadDisconnected)[0].headId, head);
  rig_->close();
  {
    auto lock = booth_->lock();
    booth_->camera(cameraOf(head)).present = true;
  }
  ASSERT_TRUE(rig_->open());
  ASSERT_EQ(eventsOf(RigEventKind::HeadReconnected).size(), 1u);
  EXPECT_EQ(eventsOf(RigEventKind::HeadReconnected)[0].headId, head);
  rig_->close();
  ASSERT_TRUE(rig_->open());
  EXPECT_EQ(eventsOf(RigEventKind::HeadReconnected).size(), 1u) << "nothing changed: nothing to say";
}

TEST_F(HardwareRigTest, ARefusedPatternFailsTheCaptureNamingTheHead) {
  openAndConfigure();
  const std::string head = group(0)[1];
  {
    auto lock = booth_->lock();
    booth_->controller(serialOf(head)).stallOnPattern = 4;
  }
  auto report = capture(0);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, ErrorCode::Device);
  EXPECT_NE(report.error().message.find("head " + head + " (controller " + serialOf(head)), std::string::npos)
      << report.error().message;
  EXPECT_TRUE(allProjectorsOff());
  EXPECT_EQ(booth_->lamps().back(), Lamp::Fault);
}

TEST_F(HardwareRigTest, ConfigureRefusesAControllerThatDoesNotFitTheRig) {
  const std::string head = wiring_.rig.heads[3].id;
  {
    auto lock = booth_->lock();
    booth_->controller(serialOf(head)).identity.patternCount = 10;
  }
  ASSERT_TRUE(rig_->open());
  auto ok = rig_->configure({});
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::Device);
  EXPECT_NE(ok.error().message.find("holds 10 patterns"), std::string::npos) << ok.error().message;
  EXPECT_NE(ok.error().message.find(head), std::string::npos) << ok.error().message;
}

TEST_F(HardwareRigTest, AbortEndsTheCaptureWithEveryProjectorOffAndTheNextCaptureWorks) {
  openAndConfigure();
  auto report = rig_->capture(0, [this](Frame&& frame) -> Status {
    if (frame.index == 6) rig_->abort();
    frames_.push_back(std::move(frame));
    return {};
  });
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, ErrorCode::Aborted);
  EXPECT_TRUE(allProjectorsOff());
  EXPECT_EQ(booth_->lamps().back(), Lamp::Idle);
  // Nothing of the abort is left behind in the cameras or the rig.
  auto again = capture(1);
  EXPECT_TRUE(again) << again.error().message;
}

TEST_F(HardwareRigTest, AStrayFrameBeforeTheTriggerIsDroppedAndALostOneFailsTheCapture) {
  openAndConfigure();
  {
    auto lock = booth_->lock();
    booth_->camera(cameraOf(group(0)[0])).strayFrameOnStart = true;
    booth_->camera(cameraOf(group(1)[1])).skipSequenceAt = 7;
  }
  auto report = capture(0);
  ASSERT_TRUE(report) << report.error().message;
  for (const Frame& frame : frames_)
    EXPECT_EQ(frame.image.at(0, 0), FakeBooth::greyOf(int(frame.index), 1000)) << frame.headId << " frame " << frame.index;
  auto lost = capture(1);
  ASSERT_FALSE(lost);
  EXPECT_EQ(lost.error().code, ErrorCode::Corrupt);
  EXPECT_NE(lost.error().message.find("head " + group(1)[1]), std::string::npos) << lost.error().message;
  EXPECT_NE(lost.error().message.find("lost a frame"), std::string::npos) << lost.error().message;
  EXPECT_TRUE(allProjectorsOff());
}

TEST_F(HardwareRigTest, AnOpeningThatClosedAgainBetweenCapturesIsReportedButDoesNotFailTheNext) {
  openAndConfigure();
  ASSERT_TRUE(capture(0));
  booth_->safetyEdge(clock_->now(), "DOOR_INTERLOCK", true);
  booth_->safetyEdge(clock_->now() + 1ms, "DOOR_INTERLOCK", false);
  clock_->advance(2ms);
  auto report = capture(1);
  EXPECT_TRUE(report) << report.error().message;
  EXPECT_EQ(eventsOf(RigEventKind::InterlockOpened).size(), 1u);
  EXPECT_EQ(eventsOf(RigEventKind::InterlockClosed).size(), 1u);
}

TEST_F(HardwareRigTest, TheDoorShutWithTheEmergencyStopStillPressedIsNotClosed) {
  openAndConfigure();
  booth_->safetyEdge(clock_->now(), "DOOR_INTERLOCK", true);
  booth_->safetyEdge(clock_->now(), "EMERGENCY_STOP", true);
  booth_->safetyEdge(clock_->now() + 1ms, "DOOR_INTERLOCK", false);
  clock_->advance(2ms);
  ASSERT_TRUE(rig_->heads());
  EXPECT_TRUE(eventsOf(RigEventKind::InterlockClosed).empty());
  EXPECT_TRUE(rig_->interlockOpen());
  EXPECT_EQ(capture(0).error().code, ErrorCode::Interlock);
  booth_->safetyEdge(clock_->now(), "EMERGENCY_STOP", false);
  ASSERT_TRUE(rig_->heads());
  EXPECT_EQ(eventsOf(RigEventKind::InterlockClosed).size(), 1u);
  EXPECT_TRUE(capture(0));
}

TEST_F(HardwareRigTest, AFailedOpenLetsGoOfEverythingAndTheNextOpenWorks) {
  booth_->failingLampChanges = 1;
  auto failed = rig_->open();
  ASSERT_FALSE(failed);
  EXPECT_NE(failed.error().message.find("lamps"), std::string::npos) << failed.error().message;
  openAndConfigure();
  auto heads = rig_->heads();
  ASSERT_TRUE(heads);
  EXPECT_EQ(heads->size(), wiring_.rig.heads.size());
  EXPECT_TRUE(capture(0));
}

TEST_F(HardwareRigTest, AControllersStatusReportWithANewFaultIsAHeadFault) {
  openAndConfigure();
  const std::string head = group(3)[0];
  {
    auto lock = booth_->lock();
    booth_->controller(serialOf(head)).faults = 0x0004;
  }
  booth_->reportStatus(serialOf(head));
  booth_->reportStatus(serialOf(head));  // the same fault again is not news
  ASSERT_TRUE(rig_->heads());
  const auto faults = eventsOf(RigEventKind::HeadFault);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].headId, head);
  EXPECT_NE(faults[0].message.find("fan stalled, 41.5 C"), std::string::npos) << faults[0].message;
}

TEST_F(HardwareRigTest, TeedIntoAFieldRecordingTheScanKeepsItsFramesAndWhatHappened) {
  test::TempFolder field;
  auto teeing = RecordingRig::create(std::move(rig_), field.path(), clock_);
  ASSERT_TRUE(teeing->open());
  ASSERT_TRUE(teeing->configure({}));
  std::size_t frames = 0;
  for (std::size_t g = 0; g < wiring_.rig.schedule.size(); ++g) {
    if (g == 2) {
      {
        auto lock = booth_->lock();
        booth_->controller(serialOf(group(2)[0])).faults = 0x0004;
      }
      booth_->reportStatus(serialOf(group(2)[0]));  // handled during the group's capture
    }
    auto report = teeing->capture(g, [&](Frame&&) -> Status {
      ++frames;
      return {};
    });
    ASSERT_TRUE(report) << report.error().message;
  }
  teeing->close();
  ASSERT_EQ(teeing->written().size(), 1u);
  auto recording = Recording::open(teeing->written()[0]);
  ASSERT_TRUE(recording) << recording.error().message;
  EXPECT_EQ(recording->manifest().heads.size(), wiring_.rig.heads.size());
  std::size_t recorded = 0;
  for (const HeadRecording& head : recording->manifest().heads) recorded += head.frames.size();
  EXPECT_EQ(recorded, frames);
  const auto& events = recording->manifest().events;
  const auto fault = std::ranges::find(events, std::string("head-fault"), &RecordedEvent::kind);
  ASSERT_NE(fault, events.end());
  EXPECT_EQ(fault->headId, group(2)[0]);
  EXPECT_NE(fault->message.find("fan stalled"), std::string::npos) << fault->message;
}

TEST_F(HardwareRigTest, HeadsReportTemperatureFaultsAndWhatIsMissing) {
  {
    auto lock = booth_->lock();
    booth_->controller(serialOf("front-low")).temperatureC = 71.5;
    booth_->controller(serialOf("front-low")).faults = 0x0001;
    booth_->camera(cameraOf("back-mid")).present = false;
  }
  ASSERT_TRUE(rig_->open());
  auto heads = rig_->heads();
  ASSERT_TRUE(heads);
  ASSERT_EQ(heads->size(), wiring_.rig.heads.size());
  auto find = [&](const std::string& id) { return *std::ranges::find(*heads, id, &HeadInfo::id); };
  EXPECT_EQ(find("front-mid").status, "ok, 41.5 C");
  EXPECT_EQ(find("front-low").status, "over temperature, 71.5 C");
  EXPECT_FALSE(find("back-mid").connected);
  EXPECT_NE(find("back-mid").status.find(cameraOf("back-mid")), std::string::npos) << find("back-mid").status;
}

TEST_F(HardwareRigTest, SelfTestPassesGoodHeadsAndNamesAProjectorThatDoesNotLight) {
  {
    auto lock = booth_->lock();
    booth_->controller(serialOf("left-mid")).lightFailed = true;
  }
  ASSERT_TRUE(rig_->open());
  auto results = rig_->selfTest(500ms);
  ASSERT_TRUE(results) << results.error().message;
  ASSERT_EQ(results->size(), wiring_.rig.heads.size());
  for (const HeadSelfTest& t : *results) {
    EXPECT_EQ(t.darkMean, FakeBooth::greyOf(1, 0)) << t.headId;
    if (t.headId == "left-mid") {
      EXPECT_FALSE(t.passed);
      ASSERT_EQ(t.problems.size(), 1u);
      EXPECT_NE(t.problems[0].find("gain only 0 grey levels"), std::string::npos) << t.problems[0];
    } else {
      EXPECT_TRUE(t.passed) << t.headId << ": " << (t.problems.empty() ? "" : t.problems[0]);
      EXPECT_EQ(t.litMean, FakeBooth::greyOf(0, 1000));
      EXPECT_EQ(t.litGain, FakeBooth::greyOf(0, 1000) - FakeBooth::greyOf(1, 0));
      EXPECT_EQ(t.temperatureC, 41.5);
      EXPECT_EQ(t.identity, "firmware 1.3, 256x192, 18 patterns");
    }
  }
  EXPECT_TRUE(allProjectorsOff());
}

TEST_F(HardwareRigTest, ADoorOpeningDuringTheSelfTestEndsItBeforeAnotherProjectorLights) {
  ASSERT_TRUE(rig_->open());
  const auto opensAt = clock_->now() + 30ms;  // during the second head's frames
  booth_->safetyEdge(opensAt, "DOOR_INTERLOCK", true);
  auto results = rig_->selfTest(500ms);
  ASSERT_FALSE(results);
  EXPECT_EQ(results.error().code, ErrorCode::Interlock) << results.error().message;
  EXPECT_TRUE(allProjectorsOff());
  auto lock = booth_->lock();
  for (const Head& head : wiring_.rig.heads) {
    const auto& log = booth_->controller(head.serial).intensities;
    EXPECT_TRUE(std::ranges::none_of(log, [&](const auto& e) { return e.first > opensAt && e.second > 0; }))
        << head.id << " was lit after the door opened";
  }
}

TEST_F(HardwareRigTest, SelfTestRefusesWithTheInterlockOpen) {
  booth_->safetyEdge(Microseconds::zero(), "DOOR_INTERLOCK", true);
  ASSERT_TRUE(rig_->open());
  EXPECT_EQ(rig_->selfTest(500ms).error().code, ErrorCode::Interlock);
  EXPECT_TRUE(booth_->triggers().empty());
}

}  // namespace
}  // namespace scanstation
