#pragma once
// A small, valid recording of the test rig (config/rigs/tc2-12-test.toml) for the tests of the
// recording format, the rig interface and the simulated rig. Every pixel, exposure and
// timestamp is a pure function of (head, frame), so a test can state what it expects without
// keeping the images it wrote.
//
// Timeline: the groups of the schedule fire one after the other, each frame period of the
// group's camera apart, with a gap between groups; within a group, head i of the group lags
// by i * kHeadLagUs (the trigger reaches the heads one after the other).

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/common/gray_image.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/rig/rig_definition.hpp"

namespace scanstation::test {

inline constexpr std::int64_t kHeadLagUs = 40;
inline constexpr std::int64_t kGroupGapUs = 5'000;

// The rig of config/rigs/tc2-12-test.toml (12 heads, 6 groups of 2, 18 patterns) with its cameras
// scaled down to kTestCameraWidth x kTestCameraHeight, the same field of view, so that a whole
// recording (216 small PNGs) is written and read in well under a second. Loaded once; throws
// std::runtime_error with the loader's message when it cannot be loaded (GoogleTest reports it
// as the test's failure).
inline constexpr int kTestCameraWidth = 80;
inline constexpr int kTestCameraHeight = 64;
const RigDefinition& testRig();

// The content of one frame: distinct for every head and frame, never uniform.
GrayImage testFrame(const RigDefinition& rig, std::string_view headId, std::size_t index);
int testExposureUs(const RigDefinition& rig, std::string_view headId, std::size_t index);
std::int64_t testTimestampUs(const RigDefinition& rig, std::string_view headId, std::size_t index);
RecordingWriter::FrameInfo testFrameInfo(const RigDefinition& rig, std::string_view headId, std::size_t index);

struct RecordingPlan {
  std::set<std::string> droppedHeads;  // heads that deliver no frame
  std::vector<RecordedEvent> events;   // handed to the writer in this order
  std::optional<GroundTruth> groundTruth;
  std::string createdBy = "scanstation unit tests";
};

// Writes the plan's recording of `rig` as a new folder `folder`.
Status writeTestRecording(const std::filesystem::path& folder, const RigDefinition& rig,
                          const RecordingPlan& plan = {});

// Whether `result` failed with `code` and a message holding every one of `parts`, for
// EXPECT_TRUE(failsWith(...)); a failure shows the code and message it got instead.
::testing::AssertionResult failsWith(const Error* error, ErrorCode code, const std::vector<std::string>& parts);
template <typename T>
::testing::AssertionResult failsWith(const Result<T>& result, ErrorCode code, const std::vector<std::string>& parts) {
  return failsWith(result ? nullptr : &result.error(), code, parts);
}

// Names the cases of a table-driven test after their `name` field:
// INSTANTIATE_TEST_SUITE_P(Prefix, Suite, ::testing::Values(Case{"Name", ...}, ...), test::CaseName());
struct CaseName {
  template <typename Case>
  std::string operator()(const ::testing::TestParamInfo<Case>& param) const {
    return param.param.name;
  }
};

// Prints a table case by its name in GoogleTest's output, instead of as raw bytes (which hold
// addresses, and so would change the test names that CTest discovers on every build). A test
// file brings it in with `using test::PrintTo;` in the namespace of its case structs.
template <typename Case>
  requires requires(const Case& c) { std::string_view(c.name); }
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

// A new, empty folder under the system's temp folder, unique to this process and test;
// removed with everything in it on destruction.
class TempFolder {
 public:
  TempFolder();
  ~TempFolder();
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Whether nothing at all is inside (no staging leftovers either).
  bool empty() const;

 private:
  std::filesystem::path path_;
};

}  // namespace scanstation::test
