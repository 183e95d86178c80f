// The rig's state machine, which lives once in the Rig base: tested against the simulated rig,
// and against a scripted backend for deliveries that the simulator never makes.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "scanstation/drivers/rig.hpp"
#include "scanstation/simulators/simulated_rig.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace fs = std::filesystem;
namespace {

using test::failsWith;
using test::PrintTo;
using test::testRig;

Status ignoreFrame(Frame&&) { return {}; }

template <typename T>
Status statusOf(const Result<T>& result) {
  if (!result) return fail(result.error());
  return {};
}

// --- against the simulated rig -----------------------------------------------------------------

class RigStateMachineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    recording_ = new test::TempFolder;
    ASSERT_TRUE(test::writeTestRecording(recordingPath(), testRig()));
  }
  static void TearDownTestSuite() {
    delete recording_;
    recording_ = nullptr;
  }
  static fs::path recordingPath() { return recording_->path() / "rec"; }

  void SetUp() override {
    SimulatedRigOptions options;
    options.recording = recordingPath();
    auto rig = SimulatedRig::create(options, std::make_shared<FakeClock>());
    ASSERT_TRUE(rig) << rig.error().message;
    rig_ = std::move(*rig);
  }

  // Brings the fresh rig to `state` (Closed, Open or Configured).
  void reach(Rig::State state) {
    if (state == Rig::State::Closed) return;
    ASSERT_TRUE(rig_->open());
    if (state == Rig::State::Open) return;
    ASSERT_TRUE(rig_->configure({}));
  }

  static inline test::TempFolder* recording_ = nullptr;
  std::unique_ptr<SimulatedRig> rig_;
};

enum class Call { Open, Heads, Configure, Capture };

struct Transition {
  const char* name;
  Rig::State from;
  Call call;
  bool allowed;
  Rig::State to;  // after the call (an illegal call changes nothing)
};

Status make(Rig& rig, Call call) {
  switch (call) {
    case Call::Open: return rig.open();
    case Call::Heads: return statusOf(rig.heads());
    case Call::Configure: return rig.configure({});
    case Call::Capture: return statusOf(rig.capture(0, ignoreFrame));
  }
  return fail(ErrorCode::InvalidInput, "no such call");
}

// How the state machine's messages name each call.
std::string verb(Call call) {
  switch (call) {
    case Call::Open: return "cannot open";
    case Call::Heads: return "cannot list heads";
    case Call::Configure: return "cannot configure";
    case Call::Capture: return "cannot capture";
  }
  return "";
}

class RigTransitionTest : public RigStateMachineTest, public ::testing::WithParamInterface<Transition> {};

TEST_P(RigTransitionTest, IsAllowedOrRefusedAsInvalidState) {
  const Transition& t = GetParam();
  reach(t.from);
  ASSERT_EQ(rig_->state(), t.from);
  const Status result = make(*rig_, t.call);
  if (t.allowed) {
    EXPECT_TRUE(result) << result.error().message;
  } else {
    EXPECT_TRUE(failsWith(result, ErrorCode::InvalidState, {verb(t.call), "while " + std::string(toString(t.from))}));
  }
  EXPECT_EQ(rig_->state(), t.to);
}

using S = Rig::State;
INSTANTIATE_TEST_SUITE_P(
    StateMachine, RigTransitionTest,
    ::testing::Values(Transition{"OpenWhenClosed", S::Closed, Call::Open, true, S::Open},
                      Transition{"HeadsWhenClosed", S::Closed, Call::Heads, false, S::Closed},
                      Transition{"ConfigureBeforeOpen", S::Closed, Call::Configure, false, S::Closed},
                      Transition{"CaptureWhenClosed", S::Closed, Call::Capture, false, S::Closed},
                      Transition{"OpenTwice", S::Open, Call::Open, false, S::Open},
                      Transition{"HeadsWhenOpen", S::Open, Call::Heads, true, S::Open},
                      Transition{"ConfigureWhenOpen", S::Open, Call::Configure, true, S::Configured},
                      Transition{"CaptureBeforeConfigure", S::Open, Call::Capture, false, S::Open},
                      Transition{"OpenWhenConfigured", S::Configured, Call::Open, false, S::Configured},
                      Transition{"HeadsWhenConfigured", S::Configured, Call::Heads, true, S::Configured},
                      Transition{"Reconfigure", S::Configured, Call::Configure, true, S::Configured},
                      Transition{"CaptureWhenConfigured", S::Configured, Call::Capture, true, S::Configured}),
    test::CaseName());

// While a capture runs (seen from its sink, on the capturing thread), every other call is refused.
TEST_F(RigStateMachineTest, NothingButAbortIsAllowedWhileCapturing) {
  reach(S::Configured);
  bool checked = false;
  auto report = rig_->capture(0, [&](Frame&&) -> Status {
    if (checked) return {};
    checked = true;
    EXPECT_EQ(rig_->state(), S::Capturing);
    for (Call call : {Call::Open, Call::Heads, Call::Configure, Call::Capture})
      EXPECT_TRUE(failsWith(make(*rig_, call), ErrorCode::InvalidState, {verb(call), "while capturing"}));
    return {};
  });
  EXPECT_TRUE(checked);
  EXPECT_TRUE(report) << report.error().message;
  EXPECT_EQ(rig_->state(), S::Configured);
}

struct BadConfiguration {
  const char* name;
  RigConfiguration configuration;
  std::vector<std::string> problem;
};

class RigBadConfigurationTest : public RigStateMachineTest, public ::testing::WithParamInterface<BadConfiguration> {};

TEST_P(RigBadConfigurationTest, IsRejectedAndTheRigStaysUnconfigured) {
  reach(S::Open);
  EXPECT_TRUE(failsWith(rig_->configure(GetParam().configuration), ErrorCode::InvalidInput, GetParam().problem));
  EXPECT_EQ(rig_->state(), S::Open);
  EXPECT_TRUE(failsWith(rig_->capture(0, ignoreFrame), ErrorCode::InvalidState, {"cannot capture while open"}));
}

RigConfiguration withExposure(const std::string& head, int exposureUs) {
  RigConfiguration configuration;
  configuration.exposureUs[head] = exposureUs;
  return configuration;
}

RigConfiguration withTimeout(Microseconds timeout) {
  RigConfiguration configuration;
  configuration.frameTimeout = timeout;
  return configuration;
}

// The longest exposure that fits one frame period of `head`'s camera, in whole microseconds
// (11111 us at the test rig's 90 fps).
int framePeriodUs(const std::string& head) { return static_cast<int>(1e6 / testRig().findHead(head)->camera.fps); }

// 20 ms is longer than a frame at any rate above 50 fps; exposures at the very edge of the frame
// period, which the rig's frame rate sets, are tested below.
INSTANTIATE_TEST_SUITE_P(
    StateMachine, RigBadConfigurationTest,
    ::testing::Values(BadConfiguration{"UnknownHead", withExposure("ghost", 5000), {"no head 'ghost'", "tc2-12-test"}},
                      BadConfiguration{"ExposureLongerThanTheFrame", withExposure("back-mid", 20000),
                                       {"back-mid", "exposure 20000 us", "frame period"}},
                      BadConfiguration{"ZeroExposure", withExposure("back-mid", 0), {"back-mid", "exposure 0 us"}},
                      BadConfiguration{"NegativeExposure", withExposure("left-low", -1), {"left-low", "exposure -1 us"}},
                      BadConfiguration{"ZeroTimeout", withTimeout(Microseconds::zero()), {"frame timeout"}},
                      BadConfiguration{"NegativeTimeout", withTimeout(Microseconds(-5)), {"frame timeout"}}),
    test::CaseName());

TEST_F(RigStateMachineTest, AnExposureOfAWholeFramePeriodIsAccepted) {
  reach(S::Open);
  const Status configured = rig_->configure(withExposure("back-mid", framePeriodUs("back-mid")));
  EXPECT_TRUE(configured) << configured.error().message;
  EXPECT_EQ(rig_->state(), S::Configured);
}

TEST_F(RigStateMachineTest, AnExposureAMicrosecondLongerThanTheFramePeriodIsRejected) {
  reach(S::Open);
  const int exposureUs = framePeriodUs("back-mid") + 1;
  EXPECT_TRUE(failsWith(rig_->configure(withExposure("back-mid", exposureUs)), ErrorCode::InvalidInput,
                        {"back-mid", "exposure " + std::to_string(exposureUs) + " us", "frame period"}));
  EXPECT_EQ(rig_->state(), S::Open);
}

TEST_F(RigStateMachineTest, CaptureRefusesAGroupPastTheSchedule) {
  reach(S::Configured);
  const std::size_t groups = testRig().schedule.size();
  EXPECT_TRUE(failsWith(rig_->capture(groups, ignoreFrame), ErrorCode::InvalidInput,
                        {"group " + std::to_string(groups), std::to_string(groups) + " groups"}));
  EXPECT_EQ(rig_->state(), S::Configured);
  EXPECT_TRUE(rig_->capture(groups - 1, ignoreFrame));
}

struct CloseCase {
  const char* name;
  Rig::State from;
};

class RigCloseTest : public RigStateMachineTest, public ::testing::WithParamInterface<CloseCase> {};

TEST_P(RigCloseTest, ClosesFromAnyStateAndCanBeReopened) {
  reach(GetParam().from);
  rig_->close();
  EXPECT_EQ(rig_->state(), S::Closed);
  for (Call call : {Call::Heads, Call::Configure, Call::Capture})
    EXPECT_TRUE(failsWith(make(*rig_, call), ErrorCode::InvalidState, {verb(call), "while closed"}));
  rig_->close();  // closing twice is harmless
  EXPECT_EQ(rig_->state(), S::Closed);

  ASSERT_TRUE(rig_->open());
  EXPECT_TRUE(rig_->heads());
  ASSERT_TRUE(rig_->configure({}));
  auto report = rig_->capture(1, ignoreFrame);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->frames, testRig().schedule[1].size() * std::size_t(testRig().patterns.frameCount()));
}

INSTANTIATE_TEST_SUITE_P(StateMachine, RigCloseTest,
                         ::testing::Values(CloseCase{"WhenClosed", S::Closed}, CloseCase{"WhenOpen", S::Open},
                                           CloseCase{"WhenConfigured", S::Configured}),
                         test::CaseName());

// --- against a scripted backend ----------------------------------------------------------------

// A backend whose heads deliver what the test says: by default every frame of the pattern set
// in order, at the pace and exposure of each head's camera; `script` may change that list
// before it is delivered.
class ScriptedRig final : public Rig {
 public:
  explicit ScriptedRig(const RigDefinition& definition) : Rig(definition, std::make_shared<FakeClock>()) {}

  Status openResult;
  std::set<std::string> absentHeads;
  std::function<void(std::vector<Frame>&)> script;
  std::vector<std::vector<std::string>> captureCalls;  // the heads each doCapture was given

 private:
  Status doOpen() override { return openResult; }
  Result<std::vector<HeadInfo>> doHeads() override {
    std::vector<HeadInfo> heads;
    for (const Head& head : definition().heads)
      heads.push_back({head.id, head.serial, !absentHeads.contains(head.id), absentHeads.contains(head.id) ? "absent" : "ok"});
    return heads;
  }
  Status doConfigure(const RigConfiguration&) override { return {}; }
  Status doCapture(std::size_t, const std::vector<std::string>& heads, const FrameSink& deliver) override {
    captureCalls.push_back(heads);
    const auto patterns = definition().patterns.frames();
    std::vector<Frame> frames;
    for (std::size_t i = 0; i < patterns.size(); ++i) {
      for (const auto& id : heads) {
        const CameraSpec& camera = definition().findHead(id)->camera;
        const Microseconds timestamp(std::llround(double(i) * 1e6 / camera.fps));
        frames.push_back({id, i, patterns[i], camera.exposureUs, timestamp, test::testFrame(definition(), id, i)});
      }
    }
    if (script) script(frames);
    for (Frame& frame : frames) {
      if (auto ok = deliver(std::move(frame)); !ok) return ok;
    }
    return {};
  }
  void doClose() override {}
};

class ScriptedRigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_.setEventHandler([this](const RigEvent& event) { events_.push_back(event); });
  }
  void openAndConfigure() {
    ASSERT_TRUE(rig_.open());
    ASSERT_TRUE(rig_.configure({}));
  }
  // Captures group 0 and returns the frames that reached the sink.
  Result<CaptureReport> capture(std::size_t group = 0) {
    delivered_.clear();
    return rig_.capture(group, [this](Frame&& frame) -> Status {
      delivered_.push_back(std::move(frame));
      return {};
    });
  }

  ScriptedRig rig_{testRig()};
  std::vector<RigEvent> events_;
  std::vector<Frame> delivered_;
};

TEST_F(ScriptedRigTest, AFailedOpenLeavesTheRigClosedAndOpenCanBeRetried) {
  rig_.openResult = fail(ErrorCode::Device, "camera front-low: no such device");
  EXPECT_TRUE(failsWith(rig_.open(), ErrorCode::Device, {"front-low", "no such device"}));
  EXPECT_EQ(rig_.state(), S::Closed);
  rig_.openResult = {};
  EXPECT_TRUE(rig_.open());
  EXPECT_EQ(rig_.state(), S::Open);
}

// The second head of group 0 and the first of group 1 are absent: each group captures the other.
TEST_F(ScriptedRigTest, HeadsAbsentAtOpenAreMissingFromCapturesAndNotAsked) {
  const auto& first = testRig().schedule[0];
  const auto& second = testRig().schedule[1];
  ASSERT_EQ(first.size(), 2u);
  ASSERT_EQ(second.size(), 2u);
  rig_.absentHeads = {first[1], second[0]};
  openAndConfigure();

  auto report = capture(0);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->headsMissing, (std::vector<std::string>{first[1]}));
  EXPECT_EQ(report->headsCaptured, (std::vector<std::string>{first[0]}));
  ASSERT_EQ(rig_.captureCalls.size(), 1u);
  EXPECT_EQ(rig_.captureCalls[0], report->headsCaptured);
  EXPECT_EQ(delivered_.size(), std::size_t(testRig().patterns.frameCount()));

  report = capture(1);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->headsMissing, (std::vector<std::string>{second[0]}));
  EXPECT_EQ(report->headsCaptured, (std::vector<std::string>{second[1]}));
  ASSERT_EQ(rig_.captureCalls.size(), 2u);
  EXPECT_EQ(rig_.captureCalls[1], report->headsCaptured);
  EXPECT_EQ(delivered_.size(), std::size_t(testRig().patterns.frameCount()));
}

TEST_F(ScriptedRigTest, AGroupWithNoConnectedHeadCapturesNothingWithoutAskingTheBackend) {
  const auto& group = testRig().schedule[2];
  rig_.absentHeads = {group.begin(), group.end()};
  openAndConfigure();
  auto report = capture(2);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->headsMissing, group);
  EXPECT_TRUE(report->headsCaptured.empty());
  EXPECT_EQ(report->frames, 0u);
  EXPECT_TRUE(rig_.captureCalls.empty());
}

// What a faulty backend may deliver, and how the base must answer it.
struct BadDelivery {
  const char* name;
  std::function<void(std::vector<Frame>&)> script;
  ErrorCode code;
  std::vector<std::string> problem;
  std::size_t deliveredBefore;  // frames that reached the sink before the fault
  bool corruptEvent;
};

class ScriptedRigBadDeliveryTest : public ScriptedRigTest, public ::testing::WithParamInterface<BadDelivery> {};

TEST_P(ScriptedRigBadDeliveryTest, StopsTheCaptureNamingTheHead) {
  const BadDelivery& c = GetParam();
  // The table below is written against this group of 18 patterns.
  ASSERT_EQ(testRig().schedule[0], (std::vector<std::string>{"front-low", "back-high"}));
  ASSERT_EQ(testRig().patterns.frameCount(), 18);
  rig_.script = c.script;
  openAndConfigure();
  EXPECT_TRUE(failsWith(capture(), c.code, c.problem));
  EXPECT_EQ(delivered_.size(), c.deliveredBefore);
  EXPECT_EQ(std::ranges::count(events_, RigEventKind::FrameCorrupt, &RigEvent::kind), c.corruptEvent ? 1 : 0);
  EXPECT_EQ(rig_.state(), S::Configured);
}

// Frames are listed frame index by frame index, group 0's 2 heads within each: f[2 * i] is
// front-low's frame i, f[2 * i + 1] back-high's.
INSTANTIATE_TEST_SUITE_P(
    Deliveries, ScriptedRigBadDeliveryTest,
    ::testing::Values(
        BadDelivery{"OutOfOrder", [](std::vector<Frame>& f) { std::swap(f[2], f[4]); }, ErrorCode::Device,
                    {"head front-low frame 2", "out of order (expected frame 1)"}, 2, false},
        BadDelivery{"SkippedFrame", [](std::vector<Frame>& f) { f.erase(f.begin() + 3); }, ErrorCode::Device,
                    {"head back-high frame 2", "expected frame 1"}, 4, false},
        BadDelivery{"TooFewFrames", [](std::vector<Frame>& f) { f.pop_back(); }, ErrorCode::Device,
                    {"head back-high", "delivered 17 of 18 frames"}, 35, false},
        BadDelivery{"AHeadOutsideTheGroup", [](std::vector<Frame>& f) { f[2].headId = "front-mid"; }, ErrorCode::Device,
                    {"'front-mid'", "not capturing in this group"}, 2, false},
        BadDelivery{"AShortFrame", [](std::vector<Frame>& f) { f[2].image.pixels.resize(100); }, ErrorCode::Corrupt,
                    {"head front-low frame 1 (black)", "corrupt frame: 100 bytes"}, 2, true},
        BadDelivery{"AFrameOfAnotherSize", [](std::vector<Frame>& f) { f[1].image = GrayImage(8, 8); },
                    ErrorCode::Corrupt, {"head back-high frame 0 (white)", "corrupt frame"}, 1, true}),
    test::CaseName());

TEST_F(ScriptedRigTest, AnAbortWhileIdleDoesNotStopTheNextCapture) {
  openAndConfigure();
  rig_.abort();
  auto report = capture();
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->frames, delivered_.size());
  EXPECT_TRUE(events_.empty());
}

TEST_F(ScriptedRigTest, AnAbortDuringTheCaptureEndsItAsAborted) {
  rig_.script = [this](std::vector<Frame>&) { rig_.abort(); };
  openAndConfigure();
  EXPECT_TRUE(failsWith(capture(), ErrorCode::Aborted, {"aborted"}));
  EXPECT_TRUE(delivered_.empty());
  EXPECT_EQ(std::ranges::count(events_, RigEventKind::CaptureAborted, &RigEvent::kind), 1);
}

}  // namespace
}  // namespace scanstation
