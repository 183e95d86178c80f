#include <gtest/gtest.h>
#include <poll.h>

#include <thread>

#include "fake_v4l2.hpp"
#include "scanstation/drivers/v4l2/v4l2_camera.hpp"

namespace scanstation {
namespace {

using testing::FakeControl;
using testing::FakeFrame;
using testing::FakeV4l2Device;
using testing::FakeV4l2Io;
using testing::frameBytes;
using BufferState = FakeV4l2Device::BufferState;

constexpr int kWidth = 8;
constexpr int kHeight = 4;
constexpr char kNode[] = "/dev/video0";
constexpr char kLink[] = "/dev/v4l/by-id/usb-Acme_HeadCam_SN0042-video-index0";

// Pixels that differ in every row, column and frame.
std::uint8_t pattern(std::uint32_t frame, int x, int y) { return static_cast<std::uint8_t>(frame * 37 + y * 11 + x); }

GrayImage expectedImage(std::uint32_t frame) {
  GrayImage image(kWidth, kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) image.at(x, y) = pattern(frame, x, y);
  return image;
}

FakeFrame patternFrame(std::uint32_t fourcc, std::uint32_t frame, std::uint32_t padding = 0) {
  FakeFrame fake;
  fake.bytes = frameBytes(fourcc, kWidth, kHeight, padding, [&](int x, int y) { return pattern(frame, x, y); });
  fake.timestamp = Microseconds(1'000'000 + 33'333 * frame);
  return fake;
}

CameraSettings settings() {
  CameraSettings s;
  s.width = kWidth;
  s.height = kHeight;
  s.exposureUs = 8'000;
  s.externalTrigger = false;
  s.buffers = 3;
  return s;
}

class V4l2CameraTest : public ::testing::Test {
 protected:
  V4l2CameraTest() : io_(std::make_shared<FakeV4l2Io>()), device_(io_->addDevice(kNode)) {
    io_->addLink(kLink, kNode);
    device_.controls = {
        {V4L2_CID_EXPOSURE_AUTO, "Auto Exposure", 0, 3, 1, 3},
        {V4L2_CID_EXPOSURE_ABSOLUTE, "Exposure Time, Absolute", 3, 2047, 1, 100},
        {V4L2_CID_GAIN, "Gain", 0, 100, 1, 0},
    };
  }

  std::unique_ptr<Camera> open(const std::string& pathOrSerial = kNode) {
    auto camera = openV4l2Camera(pathOrSerial, io_);
    EXPECT_TRUE(camera) << camera.error().message;
    return camera ? std::move(*camera) : nullptr;
  }

  std::unique_ptr<Camera> started(const CameraSettings& s = settings()) {
    auto camera = open();
    if (!camera) return nullptr;
    const auto start = camera->start(s);
    EXPECT_TRUE(start) << start.error().message;
    return camera;
  }

  std::shared_ptr<FakeV4l2Io> io_;
  FakeV4l2Device& device_;
};

TEST_F(V4l2CameraTest, OpensByPathWithTheCardBusAndTheSerialOfItsStableLink) {
  auto camera = open();
  ASSERT_TRUE(camera);
  EXPECT_EQ(camera->identity().path, kNode);
  EXPECT_EQ(camera->identity().card, "Fake Cam");
  EXPECT_EQ(camera->identity().busInfo, "usb-0000:00:14.0-3");
  EXPECT_EQ(camera->identity().serial, "SN0042");
}

TEST_F(V4l2CameraTest, OpensBySerialThroughItsByIdLink) {
  auto camera = open("SN0042");
  ASSERT_TRUE(camera);
  EXPECT_EQ(camera->identity().path, kLink);
  EXPECT_EQ(camera->identity().serial, "SN0042");
}

TEST_F(V4l2CameraTest, AnUnknownSerialIsNotFoundNamingTheCamerasPresent) {
  const auto camera = openV4l2Camera("SN9999", io_);
  ASSERT_FALSE(camera);
  EXPECT_EQ(camera.error().code, ErrorCode::NotFound);
  EXPECT_NE(camera.error().message.find("SN9999"), std::string::npos);
  EXPECT_NE(camera.error().message.find(kLink), std::string::npos);
}

TEST_F(V4l2CameraTest, AMissingNodeIsNotFoundAndAForbiddenOneNamesTheVideoGroup) {
  const auto missing = openV4l2Camera("/dev/video7", io_);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::NotFound);
  io_->openErrors[kNode] = EACCES;
  const auto forbidden = openV4l2Camera(kNode, io_);
  ASSERT_FALSE(forbidden);
  EXPECT_NE(forbidden.error().message.find("'video' group"), std::string::npos) << forbidden.error().message;
}

TEST_F(V4l2CameraTest, RefusesANodeThatCannotStreamCaptureAndClosesIt) {
  device_.capabilities = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  const auto camera = openV4l2Camera(kNode, io_);
  ASSERT_FALSE(camera);
  EXPECT_EQ(camera.error().code, ErrorCode::Unsupported);
  EXPECT_NE(camera.error().message.find("VIDEO_CAPTURE"), std::string::npos) << camera.error().message;
  EXPECT_EQ(io_->openDescriptors(), 0);
}

TEST_F(V4l2CameraTest, ListsCaptureNodesWithFormatsAndSerialsAndSaysWhyOneCouldNotBeOpened) {
  device_.formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
  io_->addDevice("/dev/video1").capabilities = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  io_->addDevice("/dev/video10");
  io_->openErrors["/dev/video10"] = EACCES;
  const auto cameras = listV4l2Cameras(io_);
  ASSERT_TRUE(cameras);
  ASSERT_EQ(cameras->size(), 2u);
  const auto& first = (*cameras)[0];
  EXPECT_EQ(first.node, kNode);
  EXPECT_EQ(first.identity.path, kLink);
  EXPECT_EQ(first.identity.serial, "SN0042");
  EXPECT_EQ(first.identity.card, "Fake Cam");
  EXPECT_EQ(first.formats, (std::vector<std::string>{"YUYV", "GREY"}));
  EXPECT_TRUE(first.problem.empty());
  EXPECT_EQ((*cameras)[1].node, "/dev/video10");
  EXPECT_NE((*cameras)[1].problem.find("permission denied"), std::string::npos);
  EXPECT_EQ(io_->openDescriptors(), 0);
}

TEST_F(V4l2CameraTest, PrefersGreyThenY16ThenYuyv) {
  device_.formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_Y16};
  auto camera = started();
  EXPECT_EQ(device_.format.pixelformat, V4L2_PIX_FMT_Y16);
  device_.formats.push_back(V4L2_PIX_FMT_GREY);
  ASSERT_TRUE(camera->start(settings()));
  EXPECT_EQ(device_.format.pixelformat, V4L2_PIX_FMT_GREY);
}

TEST_F(V4l2CameraTest, RefusesACameraWithoutAGreyFormatNamingWhatItOffers) {
  device_.formats = {V4L2_PIX_FMT_MJPEG};
  auto camera = open();
  const auto start = camera->start(settings());
  ASSERT_FALSE(start);
  EXPECT_EQ(start.error().code, ErrorCode::Unsupported);
  EXPECT_NE(start.error().message.find("MJPG"), std::string::npos) << start.error().message;
}

struct ConversionCase {
  std::uint32_t fourcc;
  std::uint32_t padding;
};

class V4l2ConversionTest : public V4l2CameraTest, public ::testing::WithParamInterface<ConversionCase> {};

TEST_P(V4l2ConversionTest, DeliversTheGreyPixelsOfEachFormatWithPaddedRows) {
  device_.formats = {GetParam().fourcc};
  device_.rowPadding = GetParam().padding;
  auto camera = started();
  for (std::uint32_t frame = 0; frame < 2; ++frame)
    device_.frames.push_back(patternFrame(GetParam().fourcc, frame, GetParam().padding));
  for (std::uint32_t frame = 0; frame < 2; ++frame) {
    const auto got = camera->waitFrame(Microseconds(100'000));
    ASSERT_TRUE(got) << got.error().message;
    EXPECT_EQ(got->image, expectedImage(frame));
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, V4l2ConversionTest,
                         ::testing::Values(ConversionCase{V4L2_PIX_FMT_GREY, 0}, ConversionCase{V4L2_PIX_FMT_GREY, 8},
                                           ConversionCase{V4L2_PIX_FMT_Y16, 0}, ConversionCase{V4L2_PIX_FMT_Y16, 4},
                                           ConversionCase{V4L2_PIX_FMT_YUYV, 0},
                                           ConversionCase{V4L2_PIX_FMT_YUYV, 16}));

TEST_F(V4l2CameraTest, RefusesADeviceThatAnswersAnotherSizeNamingBoth) {
  device_.answeredSize = {640, 480};
  auto camera = open();
  const auto start = camera->start(settings());
  ASSERT_FALSE(start);
  EXPECT_EQ(start.error().code, ErrorCode::Unsupported);
  EXPECT_NE(start.error().message.find("8x4"), std::string::npos) << start.error().message;
  EXPECT_NE(start.error().message.find("640x480"), std::string::npos) << start.error().message;
}

TEST_F(V4l2CameraTest, RefusesASizeimageTooSmallForTheFrame) {
  device_.answeredSizeImage = kWidth * kHeight - 1;
  auto camera = open();
  const auto start = camera->start(settings());
  ASSERT_FALSE(start);
  EXPECT_EQ(start.error().code, ErrorCode::Device);
  EXPECT_NE(start.error().message.find("sizeimage 31"), std::string::npos) << start.error().message;
}

TEST_F(V4l2CameraTest, SetsManualExposureInHundredMicrosecondUnitsAndTheGain) {
  CameraSettings s = settings();
  s.exposureUs = 12'345;
  s.gain = 42;
  auto camera = started(s);
  EXPECT_EQ(device_.control(V4L2_CID_EXPOSURE_AUTO)->value, V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(device_.control(V4L2_CID_EXPOSURE_ABSOLUTE)->value, 123);
  EXPECT_EQ(device_.control(V4L2_CID_GAIN)->value, 42);
}

TEST_F(V4l2CameraTest, AnExposureBeyondTheRangeIsClampedAndARefusalNamesTheClampedValue) {
  CameraSettings s = settings();
  s.exposureUs = 1'000'000;  // 10000 units, above the 2047 the camera takes
  auto camera = started(s);
  EXPECT_EQ(device_.control(V4L2_CID_EXPOSURE_ABSOLUTE)->value, 2047);

  device_.control(V4L2_CID_EXPOSURE_ABSOLUTE)->refuseWith = EIO;
  const auto start = camera->start(s);
  ASSERT_FALSE(start);
  EXPECT_EQ(start.error().code, ErrorCode::Device);
  EXPECT_NE(start.error().message.find("= 2047"), std::string::npos) << start.error().message;
  EXPECT_NE(start.error().message.find("3..2047"), std::string::npos) << start.error().message;
}

TEST_F(V4l2CameraTest, AGainAskedOfACameraWithoutGainIsUnsupported) {
  device_.controls.pop_back();
  CameraSettings s = settings();
  s.gain = 3;
  auto camera = open();
  const auto start = camera->start(s);
  ASSERT_FALSE(start);
  EXPECT_EQ(start.error().code, ErrorCode::Unsupported);
  EXPECT_NE(start.error().message.find("V4L2_CID_GAIN"), std::string::npos);
}

TEST_F(V4l2CameraTest, ExternalTriggerSetsTheTriggerModeControlFoundByName) {
  constexpr std::uint32_t kTrigger = V4L2_CID_PRIVATE_BASE + 3;
  device_.controls.push_back({kTrigger, "trigger mode", 0, 1, 1, 0});
  CameraSettings s = settings();
  s.externalTrigger = true;
  auto camera = started(s);
  EXPECT_EQ(device_.control(kTrigger)->value, 1);
  s.externalTrigger = false;
  ASSERT_TRUE(camera->start(s));
  EXPECT_EQ(device_.control(kTrigger)->value, 0);
}

TEST_F(V4l2CameraTest, ExternalTriggerOfACameraWithoutTheControlIsUnsupportedButFreeRunningIsFine) {
  CameraSettings s = settings();
  s.externalTrigger = true;
  auto camera = open();
  const auto start = camera->start(s);
  ASSERT_FALSE(start);
  EXPECT_EQ(start.error().code, ErrorCode::Unsupported);
  EXPECT_NE(start.error().message.find("Trigger Mode"), std::string::npos) << start.error().message;
  EXPECT_EQ(device_.mappings, 0);
  s.externalTrigger = false;
  EXPECT_TRUE(camera->start(s));
}

TEST_F(V4l2CameraTest, TheRingRequeuesEveryBufferAndStopGivesItBack) {
  auto camera = started();
  ASSERT_EQ(device_.buffers.size(), 3u);
  EXPECT_EQ(device_.count(BufferState::Queued), 3u);
  EXPECT_EQ(device_.mappings, 3);
  for (std::uint32_t frame = 0; frame < 10; ++frame) {
    device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, frame));
    const auto got = camera->waitFrame(Microseconds(100'000));
    ASSERT_TRUE(got) << got.error().message;
    EXPECT_EQ(got->image, expectedImage(frame));
    EXPECT_EQ(device_.count(BufferState::Queued), 3u) << "frame " << frame;
  }
  camera->stop();
  EXPECT_FALSE(device_.streaming);
  EXPECT_EQ(device_.mappings, 0);
  EXPECT_TRUE(device_.buffers.empty());
  camera->stop();  // harmless twice
  camera.reset();
  EXPECT_EQ(io_->openDescriptors(), 0);
}

TEST_F(V4l2CameraTest, StartingAgainStopsTheStreamFirst) {
  auto camera = started();
  CameraSettings s = settings();
  s.buffers = 5;
  ASSERT_TRUE(camera->start(s));
  EXPECT_EQ(device_.buffers.size(), 5u);
  EXPECT_EQ(device_.mappings, 5);
  EXPECT_EQ(device_.streamOns, 2);
}

TEST_F(V4l2CameraTest, FramesCarryTheDriversTimestampAndSequence) {
  auto camera = started();
  device_.frames = {patternFrame(V4L2_PIX_FMT_GREY, 0), patternFrame(V4L2_PIX_FMT_GREY, 1)};
  const auto first = camera->waitFrame(Microseconds(100'000));
  const auto second = camera->waitFrame(Microseconds(100'000));
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->timestamp, Microseconds(1'000'000));
  EXPECT_EQ(second->timestamp, Microseconds(1'033'333));
  EXPECT_EQ(first->sequence, 0u);
  EXPECT_EQ(second->sequence, 1u);
}

TEST_F(V4l2CameraTest, WaitingWithoutAFrameTimesOutAtTheDeadlineNamingTheCameraAndTheWait) {
  auto camera = started();
  const Microseconds begin = io_->fakeClock().now();
  const auto got = camera->waitFrame(Microseconds(45'000));
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::Timeout);
  EXPECT_EQ(io_->fakeClock().now() - begin, Microseconds(45'000));
  EXPECT_NE(got.error().message.find(kNode), std::string::npos);
  EXPECT_NE(got.error().message.find("45 ms"), std::string::npos) << got.error().message;
}

TEST_F(V4l2CameraTest, APollThatIsAlwaysReadyWaitsBetweenEmptyDequeuesInsteadOfSpinning) {
  device_.pollAlwaysReady = true;
  auto camera = started();
  const Microseconds begin = io_->fakeClock().now();
  const auto got = camera->waitFrame(Microseconds(20'000));
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::Timeout);
  EXPECT_EQ(io_->fakeClock().now() - begin, Microseconds(20'000));
  EXPECT_LE(device_.dqbufCalls, 21);  // one a millisecond
  device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, 0));
  EXPECT_TRUE(camera->waitFrame(Microseconds(20'000)));
}

TEST_F(V4l2CameraTest, AnEioIsRecoveredOnceByRestartingTheStream) {
  auto camera = started();
  device_.dqbufErrors = {EIO};
  device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, 0));
  const auto got = camera->waitFrame(Microseconds(100'000));
  ASSERT_TRUE(got) << got.error().message;
  EXPECT_EQ(got->image, expectedImage(0));
  EXPECT_EQ(device_.streamOns, 2);
  EXPECT_EQ(device_.count(BufferState::Queued), 3u);
  // A good frame in between: the next EIO is again the first.
  device_.dqbufErrors = {EIO};
  device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, 1));
  EXPECT_TRUE(camera->waitFrame(Microseconds(100'000)));
}

TEST_F(V4l2CameraTest, ASecondEioInARowFailsWithIo) {
  auto camera = started();
  device_.dqbufErrors = {EIO, EIO};
  device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, 0));
  const auto got = camera->waitFrame(Microseconds(100'000));
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::Io);
  EXPECT_NE(got.error().message.find("again right after restarting"), std::string::npos) << got.error().message;
  camera->stop();
  EXPECT_EQ(device_.mappings, 0);
}

TEST_F(V4l2CameraTest, APollErrorIsRecoveredLikeAnEio) {
  auto camera = started();
  device_.pollAnswers = {POLLERR};
  device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, 0));
  EXPECT_TRUE(camera->waitFrame(Microseconds(100'000)));
  EXPECT_EQ(device_.streamOns, 2);
}

TEST_F(V4l2CameraTest, ADamagedFrameIsCorruptAndItsBufferGoesBackToTheRing) {
  auto camera = started();
  FakeFrame damaged = patternFrame(V4L2_PIX_FMT_GREY, 0);
  damaged.flags = V4L2_BUF_FLAG_ERROR;
  FakeFrame shortFrame = patternFrame(V4L2_PIX_FMT_GREY, 1);
  shortFrame.bytesUsed = 20;
  device_.frames = {damaged, shortFrame, patternFrame(V4L2_PIX_FMT_GREY, 2)};

  const auto first = camera->waitFrame(Microseconds(100'000));
  ASSERT_FALSE(first);
  EXPECT_EQ(first.error().code, ErrorCode::Corrupt);
  EXPECT_NE(first.error().message.find("V4L2_BUF_FLAG_ERROR"), std::string::npos);
  const auto second = camera->waitFrame(Microseconds(100'000));
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().code, ErrorCode::Corrupt);
  EXPECT_NE(second.error().message.find("holds 20 bytes, short of the 32"), std::string::npos)
      << second.error().message;
  EXPECT_EQ(device_.count(BufferState::Queued), 3u);
  const auto third = camera->waitFrame(Microseconds(100'000));
  ASSERT_TRUE(third);
  EXPECT_EQ(third->image, expectedImage(2));
}

// After the first ENODEV: Disconnected from then on, no call on the dead descriptor but close.
void expectCleanlyDisconnected(std::unique_ptr<Camera> camera, FakeV4l2Device& device, FakeV4l2Io& io) {
  const auto got = camera->waitFrame(Microseconds(100'000));
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::Disconnected);
  EXPECT_NE(got.error().message.find("unplugged"), std::string::npos) << got.error().message;
  const auto again = camera->waitFrame(Microseconds(100'000));
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, ErrorCode::Disconnected);
  EXPECT_EQ(camera->start(settings()).error().code, ErrorCode::Disconnected);
  camera->stop();
  camera->stop();
  EXPECT_EQ(device.mappings, 0);
  camera.reset();
  EXPECT_EQ(device.callsAfterGone, 0);
  EXPECT_EQ(io.openDescriptors(), 0);
}

TEST_F(V4l2CameraTest, AnEnodevFromDequeueIsDisconnectedAndLeavesTheDeadDescriptorAlone) {
  auto camera = started();
  device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, 0));
  ASSERT_TRUE(camera->waitFrame(Microseconds(100'000)));
  device_.dqbufErrors = {ENODEV};
  expectCleanlyDisconnected(std::move(camera), device_, *io_);
}

TEST_F(V4l2CameraTest, AnUnplugSeenByPollIsDisconnectedAndLeavesTheDeadDescriptorAlone) {
  auto camera = started();
  device_.unplugged = true;  // poll answers POLLERR | POLLHUP, every ioctl ENODEV
  expectCleanlyDisconnected(std::move(camera), device_, *io_);
}

TEST_F(V4l2CameraTest, InterruptFromAnotherThreadAbortsTheWait) {
  auto camera = started();
  int polls = 0;
  io_->onPoll = [&] {
    if (++polls == 3) std::thread([&] { camera->interrupt(); }).join();
  };
  const auto got = camera->waitFrame(Microseconds(10'000'000));
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::Aborted);
  EXPECT_EQ(polls, 3);
  // The interrupt is spent: the next wait goes on to its frame.
  io_->onPoll = nullptr;
  device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, 0));
  EXPECT_TRUE(camera->waitFrame(Microseconds(100'000)));
}

TEST_F(V4l2CameraTest, AnInterruptBeforeTheWaitAbortsTheNextOne) {
  auto camera = started();
  device_.frames.push_back(patternFrame(V4L2_PIX_FMT_GREY, 0));
  camera->interrupt();
  const auto got = camera->waitFrame(Microseconds(100'000));
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::Aborted);
}

TEST_F(V4l2CameraTest, RefusesSettingsItCannotStreamWith) {
  auto camera = open();
  CameraSettings s = settings();
  s.buffers = 1;
  EXPECT_EQ(camera->start(s).error().code, ErrorCode::InvalidInput);
  s = settings();
  s.width = 0;
  EXPECT_EQ(camera->start(s).error().code, ErrorCode::InvalidInput);
  EXPECT_EQ(camera->waitFrame(Microseconds(1000)).error().code, ErrorCode::InvalidState);
}

TEST_F(V4l2CameraTest, ARingTheDriverCutsBelowTwoIsRefusedAndReleased) {
  device_.maxBuffers = 1;
  auto camera = open();
  const auto start = camera->start(settings());
  ASSERT_FALSE(start);
  EXPECT_EQ(start.error().code, ErrorCode::Device);
  EXPECT_TRUE(device_.buffers.empty());
}

}  // namespace
}  // namespace scanstation
