// The station-lines logic against an in-memory chip on a FakeClock: pulse widths, lamps,
// the safety state and its debouncing, event order, strobes, and the installer's messages.

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <optional>

#include "scanstation/drivers/gpio/gpio_chip.hpp"

namespace scanstation::gpio {
namespace {

using namespace std::chrono_literals;

struct FakeLine {
  std::string name;
  bool high = true;
  std::string heldBy;                 // another program's consumer: requests fail with EBUSY
  std::optional<EdgeRequest> edges;   // requested for edges
  bool requested = false;
  std::optional<bool> levelOnEdgeRequest;  // the line changes while it is being requested
};

struct SetRecord {
  unsigned offset;
  bool high;
  Microseconds at;
};

// What the test sees of the chip after the station lines took it.
struct FakeChipState {
  std::vector<FakeLine> lines;
  std::vector<Edge> timeline;  // edges the hardware will make, each arriving at its timestamp
  std::vector<SetRecord> sets;
  std::map<unsigned, Errno> failSet;
  bool answersReadsOnEdgeLines = false;  // a real kernel does; umockdev's chip does not
  int waits = 0;
};

class FakeChip final : public GpioChip {
 public:
  FakeChip(std::shared_ptr<FakeChipState> state, std::shared_ptr<FakeClock> clock)
      : state_(std::move(state)), clock_(std::move(clock)) {}

  std::string name() const override { return "gpiochip3"; }
  std::string label() const override { return "scanstation-io"; }
  SysResult<unsigned> findLine(const std::string& lineName) override {
    for (unsigned i = 0; i < state_->lines.size(); ++i)
      if (state_->lines[i].name == lineName) return i;
    return std::unexpected(ENOENT);
  }
  SysResult<GpioLineInfo> lineInfo(unsigned offset) override {
    const auto& line = state_->lines.at(offset);
    return GpioLineInfo{offset, line.name, line.heldBy, false};
  }
  SysStatus requestOutput(unsigned offset, const std::string&, bool high) override {
    if (auto taken = take(offset); !taken) return taken;
    state_->lines[offset].high = high;
    return {};
  }
  SysResult<bool> readInput(unsigned offset, const std::string&) override {
    if (!state_->lines.at(offset).heldBy.empty()) return std::unexpected(EBUSY);
    return state_->lines[offset].high;
  }
  SysStatus requestEdges(unsigned offset, const std::string&, EdgeRequest edges) override {
    if (auto taken = take(offset); !taken) return taken;
    auto& line = state_->lines[offset];
    line.edges = edges;
    if (line.levelOnEdgeRequest) line.high = *line.levelOnEdgeRequest;
    return {};
  }
  SysStatus setValue(unsigned offset, bool high) override {
    if (auto failure = state_->failSet.find(offset); failure != state_->failSet.end())
      return std::unexpected(failure->second);
    state_->lines.at(offset).high = high;
    state_->sets.push_back({offset, high, clock_->now()});
    return {};
  }
  SysResult<bool> getValue(unsigned offset) override {
    if (state_->lines.at(offset).edges && !state_->answersReadsOnEdgeLines) return std::unexpected(ENOTTY);
    return state_->lines[offset].high;
  }
  SysResult<std::vector<unsigned>> waitEdges(const std::vector<unsigned>& offsets, Microseconds timeout) override {
    ++state_->waits;
    const auto deadline = clock_->now() + timeout;
    std::optional<Microseconds> first;
    for (const auto& edge : state_->timeline)
      if (std::ranges::find(offsets, edge.offset) != offsets.end() && delivered(edge) && edge.timestamp <= deadline)
        first = std::min(first.value_or(Microseconds::max()), edge.timestamp);
    clock_->sleepUntil(first.value_or(deadline));
    std::vector<unsigned> ready;
    for (const auto& edge : state_->timeline)
      if (std::ranges::find(offsets, edge.offset) != offsets.end() && delivered(edge) &&
          edge.timestamp <= clock_->now() && std::ranges::find(ready, edge.offset) == ready.end())
        ready.push_back(edge.offset);
    return ready;
  }
  SysResult<std::vector<Edge>> readEdges(unsigned offset) override {
    std::vector<Edge> read;
    std::erase_if(state_->timeline, [&](const Edge& edge) {
      if (edge.offset != offset || edge.timestamp > clock_->now()) return false;
      if (delivered(edge)) read.push_back(edge);
      return true;
    });
    return read;
  }

 private:
  SysStatus take(unsigned offset) {
    auto& line = state_->lines.at(offset);
    if (!line.heldBy.empty() || line.requested) return std::unexpected(EBUSY);
    line.requested = true;
    return {};
  }
  bool delivered(const Edge& edge) const {
    const auto& requested = state_->lines.at(edge.offset).edges;
    return requested && (*requested == EdgeRequest::Both || edge.kind == EdgeKind::Rising);
  }

  std::shared_ptr<FakeChipState> state_;
  std::shared_ptr<FakeClock> clock_;
};

enum Offset : unsigned { kTrigger, kDoor, kStop, kIdle, kCapturing, kFault, kStrobeA, kStrobeB, kSpare };

class GpioStationLinesTest : public testing::Test {
 protected:
  GpioStationLinesTest() {
    for (const char* name : {"SCAN_TRIGGER", "DOOR_INTERLOCK", "EMERGENCY_STOP", "LAMP_IDLE", "LAMP_CAPTURING",
                             "LAMP_FAULT", "STROBE_A", "STROBE_B", "SPARE"}) {
      FakeLine line;
      line.name = name;
      state_->lines.push_back(line);
    }
    names_.chip = "scanstation-io";
    names_.strobes = {{"front-mid", "STROBE_A"}, {"back-low", "STROBE_B"}};
    clock_->advance(1'000'000us);  // away from zero, as CLOCK_MONOTONIC is
  }

  Result<std::unique_ptr<StationLines>> open() {
    return openStationLines(std::make_unique<FakeChip>(state_, clock_), names_, clock_);
  }
  std::unique_ptr<StationLines> opened() {
    auto lines = open();
    EXPECT_TRUE(lines.has_value()) << lines.error().message;
    return lines ? std::move(*lines) : nullptr;
  }
  void edge(unsigned offset, EdgeKind kind, Microseconds at) { state_->timeline.push_back({offset, kind, at}); }
  Microseconds at(Microseconds sinceStart) const { return 1'000'000us + sinceStart; }

  std::shared_ptr<FakeChipState> state_ = std::make_shared<FakeChipState>();
  std::shared_ptr<FakeClock> clock_ = std::make_shared<FakeClock>();
  StationLineNames names_;
};

TEST_F(GpioStationLinesTest, PulseHoldsTheTriggerHighForExactlyTheWidth) {
  auto lines = opened();
  ASSERT_TRUE(lines->pulseTrigger(1500us));
  ASSERT_TRUE(lines->pulseTrigger(250us));
  ASSERT_EQ(state_->sets.size(), 4u);
  for (const auto& set : state_->sets) EXPECT_EQ(set.offset, kTrigger);
  EXPECT_TRUE(state_->sets[0].high);
  EXPECT_FALSE(state_->sets[1].high);
  EXPECT_EQ(state_->sets[1].at - state_->sets[0].at, 1500us);
  EXPECT_EQ(state_->sets[3].at - state_->sets[2].at, 250us);
  EXPECT_FALSE(state_->lines[kTrigger].high);
}

TEST_F(GpioStationLinesTest, TriggerIsRequestedLowAndAPulseMustHaveAWidth) {
  state_->lines[kTrigger].high = true;
  auto lines = opened();
  EXPECT_FALSE(state_->lines[kTrigger].high);
  const auto zero = lines->pulseTrigger(0us);
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error().code, ErrorCode::InvalidInput);
  EXPECT_TRUE(state_->sets.empty());
}

TEST_F(GpioStationLinesTest, ExactlyOneLampIsLitAndNeverTwoAtOnce) {
  auto lines = opened();
  std::map<unsigned, bool> lit{{kIdle, false}, {kCapturing, false}, {kFault, false}};
  for (const Lamp lamp : {Lamp::Idle, Lamp::Capturing, Lamp::Fault, Lamp::Idle}) {
    ASSERT_TRUE(lines->setLamp(lamp));
    const unsigned expected = lamp == Lamp::Idle ? kIdle : lamp == Lamp::Capturing ? kCapturing : kFault;
    EXPECT_TRUE(state_->lines[expected].high);
    for (const unsigned other : {kIdle, kCapturing, kFault}) {
      if (other == expected) continue;
      EXPECT_FALSE(state_->lines[other].high) << state_->lines[other].name;
    }
  }
  for (const auto& set : state_->sets) {
    lit[set.offset] = set.high;
    EXPECT_LE(std::ranges::count(lit, true, &std::pair<const unsigned, bool>::second), 1);
  }
}

TEST_F(GpioStationLinesTest, SafetyStateComesFromTheInitialRead) {
  EXPECT_FALSE(*opened()->safetyOpen());

  state_ = std::make_shared<FakeChipState>(*state_);
  for (auto& line : state_->lines) line.requested = false, line.edges.reset();
  state_->lines[kStop].high = false;  // LOW: the circuit is open
  EXPECT_TRUE(*opened()->safetyOpen());
}

TEST_F(GpioStationLinesTest, AReadOnTheEdgeRequestWinsWhereTheKernelAnswersIt) {
  state_->lines[kDoor].levelOnEdgeRequest = false;  // opened between the input read and the edge request
  state_->answersReadsOnEdgeLines = true;
  EXPECT_TRUE(*opened()->safetyOpen());
}

TEST_F(GpioStationLinesTest, TheInputReadStandsWhereTheEdgeLineCannotBeRead) {
  state_->lines[kDoor].levelOnEdgeRequest = false;  // no edge is made: the fake has no edge in its timeline
  EXPECT_FALSE(*opened()->safetyOpen());
}

TEST_F(GpioStationLinesTest, EdgesOpenAndCloseTheSafetyState) {
  auto lines = opened();
  edge(kDoor, EdgeKind::Falling, at(100ms));
  edge(kDoor, EdgeKind::Rising, at(300ms));

  auto opening = lines->events(1s);
  ASSERT_TRUE(opening);
  ASSERT_EQ(opening->size(), 1u);
  EXPECT_EQ((*opening)[0].kind, LineEvent::Kind::SafetyOpened);
  EXPECT_EQ((*opening)[0].line, "DOOR_INTERLOCK");
  EXPECT_EQ((*opening)[0].timestamp, at(100ms));
  EXPECT_EQ(clock_->now(), at(100ms));  // reported as soon as it came
  EXPECT_TRUE(*lines->safetyOpen());

  auto closing = lines->events(1s);
  ASSERT_TRUE(closing);
  ASSERT_EQ(closing->size(), 1u);
  EXPECT_EQ((*closing)[0].kind, LineEvent::Kind::SafetyClosed);
  EXPECT_EQ((*closing)[0].timestamp, at(300ms));
  EXPECT_EQ(clock_->now(), at(300ms) + names_.closeSettle);  // once it has settled
  EXPECT_FALSE(*lines->safetyOpen());
}

TEST_F(GpioStationLinesTest, EventsOfAllLinesComeFromOneWaitOldestFirst) {
  auto lines = opened();
  edge(kStop, EdgeKind::Falling, at(30ms));
  edge(kStrobeB, EdgeKind::Rising, at(10ms));
  edge(kDoor, EdgeKind::Falling, at(20ms));
  edge(kStrobeA, EdgeKind::Rising, at(25ms));
  clock_->advance(50ms);

  auto events = lines->events(0us);
  ASSERT_TRUE(events);
  EXPECT_EQ(state_->waits, 1);
  ASSERT_EQ(events->size(), 4u);
  EXPECT_EQ((*events)[0].line, "STROBE_B");
  EXPECT_EQ((*events)[1].line, "DOOR_INTERLOCK");
  EXPECT_EQ((*events)[2].line, "STROBE_A");
  EXPECT_EQ((*events)[3].line, "EMERGENCY_STOP");
  for (std::size_t i = 1; i < events->size(); ++i) EXPECT_LT((*events)[i - 1].timestamp, (*events)[i].timestamp);
}

TEST_F(GpioStationLinesTest, ABouncingContactGivesOneOpeningAndOneSettledClosing) {
  auto lines = opened();
  for (int i = 0; i < 3; ++i) {
    edge(kDoor, EdgeKind::Falling, at(100ms + i * 2ms));
    edge(kDoor, EdgeKind::Rising, at(101ms + i * 2ms));
  }
  std::vector<LineEvent> seen;
  for (int call = 0; call < 5; ++call) {
    auto events = lines->events(100ms);
    ASSERT_TRUE(events);
    seen.insert(seen.end(), events->begin(), events->end());
  }
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].kind, LineEvent::Kind::SafetyOpened);
  EXPECT_EQ(seen[0].timestamp, at(100ms));
  EXPECT_EQ(seen[1].kind, LineEvent::Kind::SafetyClosed);
  EXPECT_EQ(seen[1].timestamp, at(105ms));  // the last closing edge, from which it stayed closed
  EXPECT_FALSE(*lines->safetyOpen());
}

TEST_F(GpioStationLinesTest, AClosingShorterThanTheSettleTimeIsNotReported) {
  auto lines = opened();
  edge(kStop, EdgeKind::Falling, at(100ms));
  edge(kStop, EdgeKind::Rising, at(110ms));
  edge(kStop, EdgeKind::Falling, at(115ms));
  auto first = lines->events(1s);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->size(), 1u);
  EXPECT_EQ((*first)[0].kind, LineEvent::Kind::SafetyOpened);
  auto rest = lines->events(200ms);
  ASSERT_TRUE(rest);
  EXPECT_TRUE(rest->empty());
  EXPECT_TRUE(*lines->safetyOpen());
}

TEST_F(GpioStationLinesTest, StrobesAreRisingEdgesMappedToTheirHeads) {
  auto lines = opened();
  edge(kStrobeA, EdgeKind::Rising, at(5ms));
  edge(kStrobeA, EdgeKind::Falling, at(6ms));
  edge(kStrobeB, EdgeKind::Rising, at(7ms));
  clock_->advance(10ms);
  auto events = lines->events(0us);
  ASSERT_TRUE(events);
  ASSERT_EQ(events->size(), 2u);
  EXPECT_EQ((*events)[0].kind, LineEvent::Kind::Strobe);
  EXPECT_EQ((*events)[0].headId, "front-mid");
  EXPECT_EQ((*events)[0].timestamp, at(5ms));
  EXPECT_EQ((*events)[1].headId, "back-low");
  EXPECT_EQ((*events)[1].line, "STROBE_B");
}

TEST_F(GpioStationLinesTest, AWaitWithNoEdgeTimesOutAfterItsTimeout) {
  auto lines = opened();
  const auto before = clock_->now();
  auto events = lines->events(40ms);
  ASSERT_TRUE(events);
  EXPECT_TRUE(events->empty());
  EXPECT_EQ(clock_->now() - before, 40ms);
  auto collected = lines->events(0us);
  ASSERT_TRUE(collected);
  EXPECT_TRUE(collected->empty());
  EXPECT_EQ(clock_->now() - before, 40ms);  // a zero timeout only collects
}

TEST_F(GpioStationLinesTest, SafetyOpenSeesEdgesNotYetCollectedAndKeepsThemForEvents) {
  auto lines = opened();
  edge(kDoor, EdgeKind::Falling, at(1ms));
  clock_->advance(2ms);
  EXPECT_TRUE(*lines->safetyOpen());
  auto events = lines->events(0us);
  ASSERT_TRUE(events);
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ((*events)[0].kind, LineEvent::Kind::SafetyOpened);
}

TEST_F(GpioStationLinesTest, AMissingLineIsNamedWithItsChipAndNothingIsHeld) {
  names_.lampFault = "LAMP_RED";
  auto lines = open();
  ASSERT_FALSE(lines);
  EXPECT_EQ(lines.error().code, ErrorCode::NotFound);
  EXPECT_NE(lines.error().message.find("'LAMP_RED' (fault lamp)"), std::string::npos) << lines.error().message;
  EXPECT_NE(lines.error().message.find("gpiochip3 (scanstation-io)"), std::string::npos) << lines.error().message;
  for (const auto& line : state_->lines) EXPECT_FALSE(line.requested) << line.name;
}

TEST_F(GpioStationLinesTest, ABusyLineNamesTheProgramThatHoldsIt) {
  state_->lines[kDoor].heldBy = "door-monitor";
  auto lines = open();
  ASSERT_FALSE(lines);
  EXPECT_EQ(lines.error().code, ErrorCode::Io);
  EXPECT_NE(lines.error().message.find("'DOOR_INTERLOCK' (door interlock)"), std::string::npos)
      << lines.error().message;
  EXPECT_NE(lines.error().message.find("busy: 'door-monitor' holds it"), std::string::npos) << lines.error().message;
}

TEST_F(GpioStationLinesTest, AFailingSetSaysWhichLineAndWhatTheOsSaid) {
  auto lines = opened();
  state_->failSet[kTrigger] = EIO;
  const auto pulse = lines->pulseTrigger(100us);
  ASSERT_FALSE(pulse);
  EXPECT_EQ(pulse.error().code, ErrorCode::Io);
  EXPECT_NE(pulse.error().message.find("'SCAN_TRIGGER'"), std::string::npos) << pulse.error().message;
  EXPECT_NE(pulse.error().message.find(std::strerror(EIO)), std::string::npos) << pulse.error().message;

  state_->failSet[kCapturing] = ENODEV;
  const auto lamp = lines->setLamp(Lamp::Capturing);
  ASSERT_FALSE(lamp);
  EXPECT_NE(lamp.error().message.find("capturing lamp (GPIO line 'LAMP_CAPTURING'"), std::string::npos)
      << lamp.error().message;
  EXPECT_NE(lamp.error().message.find(std::strerror(ENODEV)), std::string::npos) << lamp.error().message;
}

}  // namespace
}  // namespace scanstation::gpio
