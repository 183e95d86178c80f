// The libgpiod backend of the station's lines against an emulated gpiochip (umockdev, in this
// process): the real libgpiod calls, real fds, real time.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "emulated_gpiochip.hpp"
#include "scanstation/drivers/gpio/gpio_station_lines.hpp"

namespace scanstation {
namespace {

using namespace std::chrono_literals;
using testing::EmulatedGpioChip;

const std::vector<std::string> kStationLines{"SCAN_TRIGGER", "DOOR_INTERLOCK", "EMERGENCY_STOP", "LAMP_IDLE",
                                             "LAMP_CAPTURING", "LAMP_FAULT", "STROBE_FRONT", "", "STROBE_BACK"};

class GpioEmulatedTest : public ::testing::Test {
 protected:
  GpioEmulatedTest() {
    names_.chip = "scanstation-io";
    names_.strobes = {{"front-mid", "STROBE_FRONT"}, {"back-low", "STROBE_BACK"}};
  }
  ~GpioEmulatedTest() override {
    lines_.reset();  // releases the lines before the chip goes
    chip_.reset();
    g_object_unref(testbed_);
  }

  void addChip(std::vector<std::string> lineNames = kStationLines) {
    chip_ = std::make_unique<EmulatedGpioChip>(testbed_, "gpiochip0", "scanstation-io", std::move(lineNames));
  }
  StationLines& open() {
    auto lines = openGpioStationLines(names_, clock_);
    if (!lines) ADD_FAILURE() << lines.error().message;
    lines_ = lines ? std::move(*lines) : nullptr;
    return *lines_;
  }
  std::vector<LineEvent> eventsWithin(Microseconds timeout) {
    auto events = lines_->events(timeout);
    EXPECT_TRUE(events) << events.error().message;
    return events ? *events : std::vector<LineEvent>{};
  }

  UMockdevTestbed* testbed_ = umockdev_testbed_new();
  std::unique_ptr<EmulatedGpioChip> chip_;
  std::shared_ptr<SteadyClock> clock_ = std::make_shared<SteadyClock>();
  StationLineNames names_;
  std::unique_ptr<StationLines> lines_;
};

TEST_F(GpioEmulatedTest, OpensTheChipByLabelNameAndPathAndFindsLinesByName) {
  addChip();
  for (const char* chip : {"scanstation-io", "gpiochip0", "/dev/gpiochip0"}) {
    names_.chip = chip;
    lines_.reset();  // the previous opening's lines are released
    auto lines = openGpioStationLines(names_, clock_);
    ASSERT_TRUE(lines) << chip << ": " << lines.error().message;
    ASSERT_TRUE((*lines)->pulseTrigger(100us)) << chip;
    lines_ = std::move(*lines);
  }
  EXPECT_EQ(chip_->history("SCAN_TRIGGER").size(), 3u * 3u);  // per opening: requested low, high, low
}

TEST_F(GpioEmulatedTest, ListsTheChipsWithTheirLinesConsumersAndDirections) {
  addChip();
  open();
  auto chips = listGpioChips();
  ASSERT_TRUE(chips) << chips.error().message;
  ASSERT_EQ(chips->size(), 1u);
  const GpioChipInfo& chip = (*chips)[0];
  EXPECT_EQ(chip.name, "gpiochip0");
  EXPECT_EQ(chip.label, "scanstation-io");
  EXPECT_EQ(chip.path, "/dev/gpiochip0");
  ASSERT_EQ(chip.lines.size(), kStationLines.size());
  EXPECT_EQ(chip.lines[0].name, "SCAN_TRIGGER");
  EXPECT_EQ(chip.lines[0].consumer, "scanstationd");
  EXPECT_TRUE(chip.lines[0].output);
  EXPECT_EQ(chip.lines[1].name, "DOOR_INTERLOCK");
  EXPECT_EQ(chip.lines[1].consumer, "scanstationd");
  EXPECT_FALSE(chip.lines[1].output);
  EXPECT_EQ(chip.lines[7].name, "");
  EXPECT_EQ(chip.lines[7].consumer, "");
}

TEST_F(GpioEmulatedTest, TriggerPulsesReachTheHardwareWithTheirWidths) {
  addChip();
  auto& lines = open();
  constexpr int kPulses = 5;
  constexpr Microseconds kWidth = 2ms;
  for (int i = 0; i < kPulses; ++i) ASSERT_TRUE(lines.pulseTrigger(kWidth));
  const auto history = chip_->history("SCAN_TRIGGER");
  ASSERT_EQ(history.size(), 1u + 2u * kPulses);
  EXPECT_FALSE(history[0].high);  // requested low
  Microseconds widest{0};
  for (int i = 0; i < kPulses; ++i) {
    const auto& rise = history[1 + 2 * i];
    const auto& fall = history[2 + 2 * i];
    EXPECT_TRUE(rise.high);
    EXPECT_FALSE(fall.high);
    EXPECT_GE(fall.at - rise.at, kWidth);
    EXPECT_LT(fall.at - rise.at, kWidth + 20ms);  // real time, through umockdev's socket and thread, on a busy machine
    widest = std::max(widest, fall.at - rise.at);
  }
  std::printf("trigger pulses of %lld us: widest seen %lld us\n", static_cast<long long>(kWidth.count()),
              static_cast<long long>(widest.count()));
}

TEST_F(GpioEmulatedTest, LampsLightOneAtATime) {
  addChip();
  auto& lines = open();
  ASSERT_TRUE(lines.setLamp(Lamp::Capturing));
  ASSERT_TRUE(lines.setLamp(Lamp::Fault));
  EXPECT_TRUE(chip_->history("LAMP_FAULT").back().high);
  EXPECT_FALSE(chip_->history("LAMP_CAPTURING").back().high);
  EXPECT_FALSE(chip_->history("LAMP_IDLE").back().high);
}

TEST_F(GpioEmulatedTest, SafetyEdgesArriveAsEventsWithTheirTimestamps) {
  addChip();
  auto& lines = open();
  EXPECT_FALSE(*lines.safetyOpen());

  const auto doorOpened = chip_->drive("DOOR_INTERLOCK", false);
  ASSERT_TRUE(doorOpened);
  auto events = eventsWithin(1s);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, LineEvent::Kind::SafetyOpened);
  EXPECT_EQ(events[0].line, "DOOR_INTERLOCK");
  EXPECT_EQ(events[0].timestamp, *doorOpened);
  EXPECT_TRUE(*lines.safetyOpen());

  const auto stopPressed = chip_->drive("EMERGENCY_STOP", false);
  const auto doorClosed = chip_->drive("DOOR_INTERLOCK", true);
  ASSERT_TRUE(stopPressed && doorClosed);
  events = eventsWithin(1s);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, LineEvent::Kind::SafetyOpened);
  EXPECT_EQ(events[0].line, "EMERGENCY_STOP");
  EXPECT_EQ(events[0].timestamp, *stopPressed);
  events = eventsWithin(1s);  // the door's close, once settled
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, LineEvent::Kind::SafetyClosed);
  EXPECT_EQ(events[0].line, "DOOR_INTERLOCK");
  EXPECT_EQ(events[0].timestamp, *doorClosed);
  EXPECT_GE(clock_->now() - *doorClosed, names_.closeSettle);
  EXPECT_TRUE(*lines.safetyOpen());  // the stop is still pressed
}

TEST_F(GpioEmulatedTest, StrobesArriveAsEventsOfTheirHeads) {
  addChip();
  auto& lines = open();
  const auto front = chip_->drive("STROBE_FRONT", false);
  ASSERT_TRUE(front);  // a falling edge: no event
  const auto back = chip_->drive("STROBE_BACK", false);
  const auto frontRise = chip_->drive("STROBE_FRONT", true);
  const auto backRise = chip_->drive("STROBE_BACK", true);
  ASSERT_TRUE(back && frontRise && backRise);  // each edge is in its event fd when drive() returns
  auto events = lines.events(0us);
  ASSERT_TRUE(events) << events.error().message;
  ASSERT_EQ(events->size(), 2u);
  EXPECT_EQ((*events)[0].headId, "front-mid");
  EXPECT_EQ((*events)[0].timestamp, *frontRise);
  EXPECT_EQ((*events)[1].headId, "back-low");
  EXPECT_EQ((*events)[1].timestamp, *backRise);
}

TEST_F(GpioEmulatedTest, TheInitialStateIsReadFromTheHardware) {
  addChip();
  ASSERT_TRUE(chip_->drive("EMERGENCY_STOP", false));  // pressed before the daemon started
  EXPECT_TRUE(*open().safetyOpen());
}

TEST_F(GpioEmulatedTest, AWaitWithNoEdgeTimesOut) {
  addChip();
  auto& lines = open();
  const auto before = clock_->now();
  auto events = lines.events(50ms);
  const auto waited = clock_->now() - before;
  ASSERT_TRUE(events) << events.error().message;
  EXPECT_TRUE(events->empty());
  EXPECT_GE(waited, 50ms);
  EXPECT_LT(waited, 1s);
}

TEST_F(GpioEmulatedTest, ALineAnotherProgramHoldsIsRefusedWithItsConsumer) {
  addChip();
  ASSERT_TRUE(chip_->hold("DOOR_INTERLOCK", "door-monitor"));
  auto lines = openGpioStationLines(names_, clock_);
  ASSERT_FALSE(lines);
  EXPECT_NE(lines.error().message.find("'DOOR_INTERLOCK'"), std::string::npos) << lines.error().message;
  EXPECT_NE(lines.error().message.find("busy: 'door-monitor' holds it"), std::string::npos) << lines.error().message;
}

TEST_F(GpioEmulatedTest, AChipLackingALineIsRefusedNamingTheLineAndTheChip) {
  auto lineNames = kStationLines;
  lineNames[5] = "LAMP_RED";
  addChip(lineNames);
  auto lines = openGpioStationLines(names_, clock_);
  ASSERT_FALSE(lines);
  EXPECT_EQ(lines.error().code, ErrorCode::NotFound);
  EXPECT_NE(lines.error().message.find("'LAMP_FAULT'"), std::string::npos) << lines.error().message;
  EXPECT_NE(lines.error().message.find("gpiochip0 (scanstation-io)"), std::string::npos) << lines.error().message;
}

TEST_F(GpioEmulatedTest, AMissingChipIsNotFound) {
  addChip();
  names_.chip = "scanstation-relays";
  auto lines = openGpioStationLines(names_, clock_);
  ASSERT_FALSE(lines);
  EXPECT_EQ(lines.error().code, ErrorCode::NotFound);
  EXPECT_NE(lines.error().message.find("'scanstation-relays'"), std::string::npos) << lines.error().message;
}

// The figure: from an edge the hardware makes to the event that events() returns to a waiter.
TEST_F(GpioEmulatedTest, EdgeToEventLatency) {
  addChip();
  auto& lines = open();
  constexpr int kEdges = 40;
  std::vector<Microseconds> latencies;
  ASSERT_TRUE(chip_->drive("STROBE_FRONT", false));  // lines read high until driven; a falling edge makes no event
  for (int i = 0; i < kEdges; ++i) {
    std::vector<LineEvent> events;
    Microseconds returned{0};
    std::thread waiter([&] {
      events = lines.events(1s).value_or(std::vector<LineEvent>{});
      returned = clock_->now();
    });
    std::this_thread::sleep_for(2ms);  // the waiter is in its wait by now
    const auto rise = chip_->drive("STROBE_FRONT", true);
    waiter.join();
    ASSERT_TRUE(rise);
    ASSERT_TRUE(chip_->drive("STROBE_FRONT", false));
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].timestamp, *rise);
    latencies.push_back(returned - *rise);
  }
  std::ranges::sort(latencies);
  std::printf("edge to event through umockdev (%d edges): min %lld us, median %lld us, max %lld us\n", kEdges,
              static_cast<long long>(latencies.front().count()),
              static_cast<long long>(latencies[latencies.size() / 2].count()),
              static_cast<long long>(latencies.back().count()));
  EXPECT_LT(latencies[latencies.size() / 2], 50ms);
}

}  // namespace
}  // namespace scanstation
