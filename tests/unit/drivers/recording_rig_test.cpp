// The recording rig: what a rig captures, teed into a field recording that the simulated rig
// replays to the same frames; a session that did not capture every group leaves nothing.
#include <gtest/gtest.h>

#include "scanstation/common/files.hpp"
#include "scanstation/drivers/recording/recording_rig.hpp"
#include "scanstation/simulators/simulated_rig.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace fs = std::filesystem;
namespace {

using test::testRig;

class RecordingRigTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(test::writeTestRecording(source(), testRig())); }

  fs::path source() const { return temp_.path() / "source"; }
  fs::path field() const { return temp_.path() / "field"; }

  SimulatedRigOptions replaying(const fs::path& recording) const {
    SimulatedRigOptions options;
    options.recording = recording;
    return options;
  }

  std::unique_ptr<RecordingRig> teeing(SimulatedRigOptions options) {
    auto inner = SimulatedRig::create(std::move(options), clock_);
    EXPECT_TRUE(inner) << inner.error().message;
    return RecordingRig::create(std::move(*inner), field(), clock_);
  }

  // Opens, configures and fires every group; the first failure is returned.
  Status scan(Rig& rig, std::vector<Frame>& frames) {
    if (auto ok = rig.open(); !ok) return ok;
    if (auto ok = rig.configure({}); !ok) return ok;
    for (std::size_t g = 0; g < rig.definition().schedule.size(); ++g) {
      auto report = rig.capture(g, [&](Frame&& frame) -> Status {
        frames.push_back(std::move(frame));
        return {};
      });
      if (!report) return fail(report.error());
    }
    return {};
  }

  test::TempFolder temp_;
  std::shared_ptr<FakeClock> clock_ = std::make_shared<FakeClock>();
};

TEST_F(RecordingRigTest, ATeedScanReplaysToTheSameFrames) {
  auto rig = teeing(replaying(source()));
  std::vector<Frame> live;
  ASSERT_TRUE(scan(*rig, live));
  rig->close();
  ASSERT_EQ(rig->written().size(), 1u);
  const fs::path recorded = rig->written()[0];
  EXPECT_EQ(recorded.parent_path(), field());
  EXPECT_EQ(recorded.filename().string().rfind("field-", 0), 0u) << recorded;

  auto replay = SimulatedRig::create(replaying(recorded), clock_);
  ASSERT_TRUE(replay) << replay.error().message;
  std::vector<Frame> replayed;
  ASSERT_TRUE(scan(**replay, replayed));
  ASSERT_EQ(replayed.size(), live.size());
  for (std::size_t i = 0; i < live.size(); ++i) {
    EXPECT_EQ(replayed[i].headId, live[i].headId);
    EXPECT_EQ(replayed[i].index, live[i].index);
    EXPECT_EQ(replayed[i].timestamp, live[i].timestamp);
    EXPECT_EQ(replayed[i].exposureUs, live[i].exposureUs);
    EXPECT_TRUE(replayed[i].image == live[i].image) << live[i].headId << " frame " << live[i].index;
  }
}

TEST_F(RecordingRigTest, EachSessionIsARecordingOfItsOwn) {
  auto rig = teeing(replaying(source()));
  for (int session = 0; session < 2; ++session) {
    std::vector<Frame> frames;
    ASSERT_TRUE(scan(*rig, frames));
    rig->close();
  }
  ASSERT_EQ(rig->written().size(), 2u);
  EXPECT_NE(rig->written()[0], rig->written()[1]);
  EXPECT_TRUE(Recording::open(rig->written()[1]));
}

TEST_F(RecordingRigTest, AScanStoppedByTheInterlockLeavesNothingButPassesTheEventOn) {
  SimulatedRigOptions options = replaying(source());
  options.interlockOpensAt = Microseconds(30'000);
  auto rig = teeing(options);
  std::vector<RigEvent> events;
  rig->setEventHandler([&](const RigEvent& event) { events.push_back(event); });
  std::vector<Frame> frames;
  auto ok = scan(*rig, frames);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::Interlock);
  EXPECT_TRUE(rig->interlockOpen());
  rig->close();
  EXPECT_TRUE(rig->written().empty());
  EXPECT_TRUE(fs::is_empty(field())) << "an unfinished recording was left in " << field();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0].kind, RigEventKind::InterlockOpened);
}

TEST_F(RecordingRigTest, AnUnwritableFieldFolderIsRefusedAtOpenNamingIt) {
  ASSERT_TRUE(writeFileAtomically(temp_.path() / "field", "a file, not a folder"));
  auto rig = teeing(replaying(source()));
  auto ok = rig->open();
  ASSERT_FALSE(ok);
  EXPECT_NE(ok.error().message.find(field().string()), std::string::npos) << ok.error().message;
}

}  // namespace
}  // namespace scanstation
