// The simulated rig: its address, a faithful replay of a recording, and each injected fault
// reaching the caller both as an error and as an event.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "scanstation/common/clock.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/simulators/simulated_rig.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace fs = std::filesystem;
namespace {

using test::failsWith;
using test::PrintTo;
using test::testRig;

// --- the address -----------------------------------------------------------------------------

TEST(SimulatedRigAddressTest, ParsesEveryKey) {
  auto options = parseSimulatedRigAddress(
      "sim:/data/scans/a b?pace=real&disconnect=front-low:3&timeout=back-mid:7&corrupt=left-low:2"
      "&interlock_ms=12.5&disconnect=right-high:0");
  ASSERT_TRUE(options) << options.error().message;
  EXPECT_EQ(options->recording, fs::path("/data/scans/a b"));
  EXPECT_TRUE(options->realTimePacing);
  auto faults = [](const std::vector<SimulatedRigOptions::FrameFault>& list) {
    std::vector<std::pair<std::string, std::size_t>> out;
    for (const auto& f : list) out.emplace_back(f.headId, f.frame);
    return out;
  };
  using Faults = std::vector<std::pair<std::string, std::size_t>>;
  EXPECT_EQ(faults(options->disconnects), (Faults{{"front-low", 3}, {"right-high", 0}}));
  EXPECT_EQ(faults(options->timeouts), (Faults{{"back-mid", 7}}));
  EXPECT_EQ(faults(options->corruptions), (Faults{{"left-low", 2}}));
  EXPECT_EQ(options->interlockOpensAt, Microseconds(12'500));
}

TEST(SimulatedRigAddressTest, APlainFolderReplaysFastWithoutFaults) {
  auto options = parseSimulatedRigAddress("sim:recordings/scan-1");
  ASSERT_TRUE(options) << options.error().message;
  EXPECT_EQ(options->recording, fs::path("recordings/scan-1"));
  EXPECT_FALSE(options->realTimePacing);
  EXPECT_TRUE(options->disconnects.empty() && options->timeouts.empty() && options->corruptions.empty());
  EXPECT_FALSE(options->interlockOpensAt);
  EXPECT_FALSE(parseSimulatedRigAddress("sim:x?pace=fast").value().realTimePacing);
}

struct BadAddress {
  const char* name;
  std::string address;
  std::string problem;  // what the message must name
};

class SimulatedRigBadAddressTest : public ::testing::TestWithParam<BadAddress> {};

TEST_P(SimulatedRigBadAddressTest, IsRejectedNamingThePart) {
  const auto& c = GetParam();
  EXPECT_TRUE(failsWith(parseSimulatedRigAddress(c.address), ErrorCode::InvalidInput,
                        {"rig address '" + c.address + "'", c.problem}));
}

INSTANTIATE_TEST_SUITE_P(
    Address, SimulatedRigBadAddressTest,
    ::testing::Values(BadAddress{"OtherScheme", "v4l2:/dev/video0", "must start with 'sim:'"},
                      BadAddress{"NoFolder", "sim:?pace=real", "no recording folder"},
                      BadAddress{"NotKeyValue", "sim:x?pace", "'pace' is not key=value"},
                      BadAddress{"UnknownPace", "sim:x?pace=slow", "pace must be 'fast' or 'real'"},
                      BadAddress{"UnknownKey", "sim:x?colour=red", "unknown key 'colour'"},
                      BadAddress{"FaultWithoutFrame", "sim:x?disconnect=front-low", "disconnect=front-low: expected HEAD:FRAME"},
                      BadAddress{"FaultWithoutHead", "sim:x?timeout=:3", "timeout=:3: expected HEAD:FRAME"},
                      BadAddress{"FaultFrameNotANumber", "sim:x?corrupt=left-low:two", "corrupt=left-low:two"},
                      BadAddress{"FaultFrameNegative", "sim:x?corrupt=left-low:-1", "corrupt=left-low:-1"},
                      BadAddress{"InterlockNotANumber", "sim:x?interlock_ms=soon", "interlock_ms"},
                      BadAddress{"InterlockNegative", "sim:x?interlock_ms=-5", "interlock_ms"},
                      BadAddress{"InterlockNotFinite", "sim:x?interlock_ms=inf", "interlock_ms"},
                      BadAddress{"InterlockNan", "sim:x?interlock_ms=nan", "interlock_ms"},
                      BadAddress{"InterlockTooLate", "sim:x?interlock_ms=1e300", "interlock_ms"},
                      BadAddress{"BadPartAfterGoodOnes", "sim:x?pace=real&timeout=front-low:1&pace=", "pace"}),
    test::CaseName());

// --- replay ----------------------------------------------------------------------------------

constexpr std::string_view kDroppedHead = "front-mid";

std::size_t frameCount() { return std::size_t(testRig().patterns.frameCount()); }

// Every frame a capture delivered, with the rig's clock when it arrived.
struct Delivery {
  Frame frame;
  Microseconds arrival;
};

class SimulatedRigTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    recordings_ = new test::TempFolder;
    ASSERT_TRUE(test::writeTestRecording(fullRecording(), testRig()));
    test::RecordingPlan dropped;
    dropped.droppedHeads = {std::string(kDroppedHead)};
    ASSERT_TRUE(test::writeTestRecording(droppedRecording(), testRig(), dropped));
  }
  static void TearDownTestSuite() {
    delete recordings_;
    recordings_ = nullptr;
  }
  static fs::path fullRecording() { return recordings_->path() / "full"; }
  static fs::path droppedRecording() { return recordings_->path() / "dropped"; }

  // A simulated rig on `recording` with `query` appended to its address, open and configured,
  // on clock_ unless given another clock.
  std::unique_ptr<SimulatedRig> openRig(const std::string& query, const RigConfiguration& configuration = {},
                                        const fs::path& recording = fullRecording(),
                                        std::shared_ptr<Clock> clock = nullptr) {
    auto options = parseSimulatedRigAddress("sim:" + recording.string() + query);
    EXPECT_TRUE(options) << options.error().message;
    if (!options) return nullptr;
    auto rig = SimulatedRig::create(*options, clock ? std::move(clock) : clock_);
    EXPECT_TRUE(rig) << rig.error().message;
    if (!rig) return nullptr;
    (*rig)->setEventHandler([this](const RigEvent& event) {
      std::lock_guard lock(eventsMutex_);
      events_.push_back(event);
    });
    EXPECT_TRUE((*rig)->open());
    EXPECT_TRUE((*rig)->configure(configuration));
    return std::move(*rig);
  }

  Result<CaptureReport> capture(Rig& rig, std::size_t group) {
    deliveries_.clear();
    return rig.capture(group, [&](Frame&& frame) -> Status {
      deliveries_.push_back({std::move(frame), clock_->now()});
      return {};
    });
  }

  std::size_t deliveredOf(std::string_view head) const {
    return std::size_t(std::ranges::count(deliveries_, head, [](const Delivery& d) { return d.frame.headId; }));
  }

  // The events of `kind` so far.
  std::vector<RigEvent> events(RigEventKind kind) const {
    std::lock_guard lock(eventsMutex_);
    std::vector<RigEvent> out;
    std::ranges::copy_if(events_, std::back_inserter(out), [&](const RigEvent& e) { return e.kind == kind; });
    return out;
  }

  // Expects exactly one event of `kind`, about `head`.
  void expectOneEvent(RigEventKind kind, std::string_view head) const {
    const auto found = events(kind);
    ASSERT_EQ(found.size(), 1u) << "events of kind " << toString(kind);
    EXPECT_EQ(found.front().headId, head);
    EXPECT_FALSE(found.front().message.empty());
  }

  static inline test::TempFolder* recordings_ = nullptr;
  std::shared_ptr<FakeClock> clock_ = std::make_shared<FakeClock>();
  std::vector<Delivery> deliveries_;
  mutable std::mutex eventsMutex_;
  std::vector<RigEvent> events_;
};

TEST_F(SimulatedRigTest, ReplaysEveryFrameOfEveryGroupInOrderAndUnchanged) {
  auto recording = Recording::open(fullRecording());
  ASSERT_TRUE(recording) << recording.error().message;
  auto rig = openRig("");
  ASSERT_TRUE(rig);
  const auto patterns = testRig().patterns.frames();
  for (std::size_t group = 0; group < testRig().schedule.size(); ++group) {
    SCOPED_TRACE("group " + std::to_string(group));
    const auto& members = testRig().schedule[group];
    auto report = capture(*rig, group);
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_EQ(report->group, group);
    EXPECT_EQ(report->headsCaptured, members);
    EXPECT_TRUE(report->headsMissing.empty());
    EXPECT_EQ(report->frames, members.size() * frameCount());
    ASSERT_EQ(deliveries_.size(), members.size() * frameCount());

    std::map<std::string, std::size_t> next;
    for (std::size_t d = 0; d < deliveries_.size(); ++d) {
      const Frame& frame = deliveries_[d].frame;
      if (d > 0) {
        EXPECT_GE(frame.timestamp, deliveries_[d - 1].frame.timestamp) << "delivered out of time order";
      }
      ASSERT_NE(std::ranges::find(members, frame.headId), members.end()) << frame.headId;
      EXPECT_EQ(frame.index, next[frame.headId]++) << frame.headId;
      const HeadRecording& head = *recording->manifest().findHead(frame.headId);
      const FrameRecord& recorded = head.frames.at(frame.index);
      EXPECT_EQ(frame.pattern, patterns[frame.index]);
      EXPECT_EQ(frame.timestamp, Microseconds(recorded.timestampUs));
      EXPECT_EQ(frame.exposureUs, recorded.exposureUs);
      EXPECT_TRUE(frame.image == recording->loadFrame(head, frame.index).value()) << recorded.file << ": pixels differ";
    }
    for (const auto& id : members) EXPECT_EQ(next[id], frameCount()) << id;
  }
  EXPECT_TRUE(events_.empty());
  EXPECT_EQ(rig->state(), Rig::State::Configured);
}

TEST_F(SimulatedRigTest, AHeadAbsentFromTheRecordingIsDisconnectedAndMissing) {
  auto rig = openRig("", {}, droppedRecording());
  ASSERT_TRUE(rig);
  auto heads = rig->heads();
  ASSERT_TRUE(heads) << heads.error().message;
  ASSERT_EQ(heads->size(), testRig().heads.size());
  for (const HeadInfo& head : *heads) {
    EXPECT_EQ(head.connected, head.id != kDroppedHead) << head.id;
    EXPECT_EQ(head.serial, testRig().findHead(head.id)->serial);
  }
  const std::size_t group = testRig().groupOf(kDroppedHead).value();
  std::vector<std::string> others = testRig().schedule[group];
  std::erase(others, kDroppedHead);

  auto report = capture(*rig, group);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->headsMissing, std::vector<std::string>{std::string(kDroppedHead)});
  EXPECT_EQ(report->headsCaptured, others);
  EXPECT_EQ(deliveredOf(kDroppedHead), 0u);
  for (const auto& id : others) EXPECT_EQ(deliveredOf(id), frameCount()) << id;
}

TEST_F(SimulatedRigTest, ADisconnectAfterKFramesFailsTheCaptureAndLeavesTheHeadMissing) {
  const std::string head = testRig().schedule[0][0];
  auto rig = openRig("?disconnect=" + head + ":5");
  ASSERT_TRUE(rig);
  EXPECT_TRUE(failsWith(capture(*rig, 0), ErrorCode::Disconnected, {head, "after 5 frames"}));
  EXPECT_EQ(deliveredOf(head), 5u);
  expectOneEvent(RigEventKind::HeadDisconnected, head);
  EXPECT_EQ(rig->state(), Rig::State::Configured);

  auto heads = rig->heads();
  ASSERT_TRUE(heads);
  EXPECT_FALSE(std::ranges::find(*heads, head, &HeadInfo::id)->connected);

  auto again = capture(*rig, 0);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->headsMissing, std::vector<std::string>{head});
  EXPECT_EQ(deliveredOf(head), 0u);
  EXPECT_EQ(again->frames, (testRig().schedule[0].size() - 1) * frameCount());
}

TEST_F(SimulatedRigTest, AMissingFrameTimesOutAfterTheConfiguredTimeout) {
  const std::string head = testRig().schedule[0][1];
  RigConfiguration configuration;
  configuration.frameTimeout = Microseconds(250'000);
  auto rig = openRig("?timeout=" + head + ":3", configuration);
  ASSERT_TRUE(rig);
  const Microseconds start = clock_->now();
  EXPECT_TRUE(failsWith(capture(*rig, 0), ErrorCode::Timeout, {head, "frame 3", "250 ms"}));
  EXPECT_GE(clock_->now() - start, configuration.frameTimeout);
  EXPECT_EQ(deliveredOf(head), 3u);
  expectOneEvent(RigEventKind::HeadTimeout, head);
}

TEST_F(SimulatedRigTest, ACorruptFrameFailsTheCaptureNamingHeadAndFrame) {
  // Not the group's first head: its corrupt frame comes after the first head's frame 4.
  ASSERT_GE(testRig().schedule[0].size(), 2u);
  const std::string head = testRig().schedule[0].back();
  auto rig = openRig("?corrupt=" + head + ":4");
  ASSERT_TRUE(rig);
  EXPECT_TRUE(failsWith(capture(*rig, 0), ErrorCode::Corrupt, {"head " + head, "frame 4", "corrupt"}));
  EXPECT_EQ(deliveredOf(head), 4u);
  expectOneEvent(RigEventKind::FrameCorrupt, head);
}

TEST_F(SimulatedRigTest, TheInterlockStopsTheScanAtItsTimeAndBlocksLaterCaptures) {
  // Opens in group 1, between the first head's frames 5 and 6.
  const auto opensMs = test::testTimestampUs(testRig(), testRig().schedule[1][0], 6) / 1000;
  const Microseconds opensAt(opensMs * 1000);
  auto rig = openRig("?interlock_ms=" + std::to_string(opensMs));
  ASSERT_TRUE(rig);
  ASSERT_TRUE(capture(*rig, 0));  // entirely before the interlock opens
  EXPECT_FALSE(rig->interlockOpen());

  EXPECT_TRUE(failsWith(capture(*rig, 1), ErrorCode::Interlock, {"interlock", std::to_string(opensMs) + " ms"}));
  expectOneEvent(RigEventKind::InterlockOpened, "");
  EXPECT_TRUE(rig->interlockOpen());
  std::size_t before = 0;
  for (const auto& id : testRig().schedule[1]) {
    for (std::size_t i = 0; i < frameCount(); ++i) before += test::testTimestampUs(testRig(), id, i) < opensAt.count();
  }
  EXPECT_GT(before, 0u);
  EXPECT_EQ(deliveries_.size(), before);
  for (const auto& d : deliveries_) EXPECT_LT(d.frame.timestamp, opensAt) << d.frame.headId << " frame " << d.frame.index;

  for (std::size_t group : {0u, 2u}) {
    EXPECT_TRUE(failsWith(capture(*rig, group), ErrorCode::Interlock, {"interlock is open"}));
    EXPECT_TRUE(deliveries_.empty());
  }
}

TEST_F(SimulatedRigTest, ASinkErrorStopsTheCaptureWithThatError) {
  auto rig = openRig("");
  ASSERT_TRUE(rig);
  int calls = 0;
  auto failing = rig->capture(0, [&](Frame&&) -> Status {
    if (++calls == 3) return fail(ErrorCode::Io, "store: disk full");
    return {};
  });
  EXPECT_TRUE(failsWith(failing, ErrorCode::Io, {"store: disk full"}));
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(rig->state(), Rig::State::Configured);
  EXPECT_TRUE(capture(*rig, 0));  // the rig is fine
}

// The steady clock, with one twist: the first time the capturing thread sleeps, it stays
// asleep until `onFirstSleep` (run on another thread) has returned.
class SteadyClockPausingOnce final : public Clock {
 public:
  std::function<void()> onFirstSleep;

  Microseconds now() const override { return steady_.now(); }
  void sleepUntil(Microseconds t) override {
    if (!paused_) {
      paused_ = true;
      std::thread(onFirstSleep).join();
    }
    steady_.sleepUntil(t);
  }

 private:
  SteadyClock steady_;
  bool paused_ = false;
};

TEST_F(SimulatedRigTest, AbortFromAnotherThreadEndsAPacedCapture) {
  auto clock = std::make_shared<SteadyClockPausingOnce>();
  auto rig = openRig("?pace=real", {}, fullRecording(), clock);
  ASSERT_TRUE(rig);
  clock->onFirstSleep = [&rig] { rig->abort(); };
  EXPECT_TRUE(failsWith(capture(*rig, 0), ErrorCode::Aborted, {"aborted"}));
  EXPECT_GT(deliveries_.size(), 0u);
  EXPECT_LT(deliveries_.size(), testRig().schedule[0].size() * frameCount());
  expectOneEvent(RigEventKind::CaptureAborted, "");
  EXPECT_EQ(rig->state(), Rig::State::Configured);
}

TEST_F(SimulatedRigTest, RealPaceDeliversEachFrameAtItsRecordedTime) {
  auto rig = openRig("?pace=real");
  ASSERT_TRUE(rig);
  for (std::size_t group = 0; group < testRig().schedule.size(); ++group) {
    SCOPED_TRACE("group " + std::to_string(group));
    const Microseconds start = clock_->now();
    auto report = capture(*rig, group);
    ASSERT_TRUE(report) << report.error().message;
    ASSERT_FALSE(deliveries_.empty());
    const Microseconds first = deliveries_.front().frame.timestamp;
    for (const auto& d : deliveries_) EXPECT_EQ(d.arrival - start, d.frame.timestamp - first);
    const Microseconds span = deliveries_.back().frame.timestamp - first;
    EXPECT_GT(span, Microseconds::zero());
    EXPECT_EQ(clock_->now() - start, span);
    EXPECT_EQ(report->duration, span);
  }
}

TEST_F(SimulatedRigTest, FastPaceDoesNotWaitForTheClock) {
  auto rig = openRig("?pace=fast");
  ASSERT_TRUE(rig);
  auto report = capture(*rig, 0);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(clock_->now(), Microseconds::zero());
  EXPECT_EQ(report->duration, Microseconds::zero());
}

TEST_F(SimulatedRigTest, CreateRejectsAFaultOnAHeadTheRigDoesNotHave) {
  auto options = parseSimulatedRigAddress("sim:" + fullRecording().string() + "?corrupt=ghost:1").value();
  EXPECT_TRUE(failsWith(SimulatedRig::create(options, clock_), ErrorCode::InvalidInput, {"'ghost'", testRig().name}));
}

TEST_F(SimulatedRigTest, CreateRejectsAFaultPastTheLastFrame) {
  const std::string fault = "timeout=back-low:" + std::to_string(frameCount());
  auto options = parseSimulatedRigAddress("sim:" + fullRecording().string() + "?" + fault).value();
  EXPECT_TRUE(failsWith(SimulatedRig::create(options, clock_), ErrorCode::InvalidInput,
                        {fault, std::to_string(frameCount()) + " frames"}));
}

TEST_F(SimulatedRigTest, CreateFailsOnAMissingRecording) {
  auto options = parseSimulatedRigAddress("sim:" + (recordings_->path() / "nope").string()).value();
  EXPECT_TRUE(failsWith(SimulatedRig::create(options, clock_), ErrorCode::NotFound, {"nope"}));
}

}  // namespace
}  // namespace scanstation
