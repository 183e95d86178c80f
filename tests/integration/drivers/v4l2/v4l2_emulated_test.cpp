// The V4L2 camera through the real open/ioctl/mmap/poll, against cameras that umockdev
// emulates (emulated_camera.hpp). Run under umockdev-wrapper (the main sees to it).

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <atomic>
#include <chrono>
#include <cstdio>

#include "emulated_camera.hpp"
#include "scanstation/drivers/v4l2/v4l2_camera.hpp"

namespace scanstation {
namespace {

using testing::EmulatedCamera;
using testing::EmulatedCameraSpec;

constexpr Microseconds kWait{1'000'000};

// Every pixel depends on the frame's sequence, so a frame served twice or out of order shows.
GrayImage sequencePattern(int width, int height, std::uint32_t sequence) {
  GrayImage image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) image.at(x, y) = static_cast<std::uint8_t>(sequence * 29 + x + 3 * y);
  return image;
}

CameraSettings settings(int width, int height) {
  CameraSettings s;
  s.width = width;
  s.height = height;
  s.exposureUs = 5'000;
  s.gain = 12;
  s.externalTrigger = true;
  s.buffers = 4;
  return s;
}

class V4l2EmulatedTest : public ::testing::Test {
 protected:
  V4l2EmulatedTest() : testbed_(umockdev_testbed_new()) {}
  ~V4l2EmulatedTest() override {
    cameras_.clear();
    g_object_unref(testbed_);
  }

  EmulatedCamera& attach(EmulatedCameraSpec spec) {
    auto camera = EmulatedCamera::attach(testbed_, std::move(spec));
    EXPECT_TRUE(camera) << camera.error().message;
    cameras_.push_back(std::move(*camera));
    return *cameras_.back();
  }

  std::unique_ptr<Camera> open(const std::string& pathOrSerial) {
    auto camera = openV4l2Camera(pathOrSerial);
    EXPECT_TRUE(camera) << camera.error().message;
    return camera ? std::move(*camera) : nullptr;
  }

  UMockdevTestbed* testbed_;
  std::vector<std::unique_ptr<EmulatedCamera>> cameras_;
};

TEST_F(V4l2EmulatedTest, OpensByPathAndBySerialAndListsTheCamera) {
  EmulatedCameraSpec spec;
  spec.serial = "SN7731";
  spec.formats = {"YUYV", "GREY"};
  auto& emulated = attach(spec);

  auto byPath = open(emulated.nodePath());
  ASSERT_TRUE(byPath);
  EXPECT_EQ(byPath->identity().card, "Emulated HeadCam");
  EXPECT_EQ(byPath->identity().busInfo, "usb-0000:00:14.0-1");
  EXPECT_EQ(byPath->identity().serial, "SN7731");
  auto bySerial = open("SN7731");
  ASSERT_TRUE(bySerial);
  EXPECT_EQ(bySerial->identity().path, emulated.byIdPath());

  const auto cameras = listV4l2Cameras();
  ASSERT_TRUE(cameras) << cameras.error().message;
  ASSERT_EQ(cameras->size(), 1u);
  EXPECT_EQ((*cameras)[0].node, "/dev/video0");
  EXPECT_EQ((*cameras)[0].identity.path, emulated.byIdPath());
  EXPECT_EQ((*cameras)[0].identity.serial, "SN7731");
  EXPECT_EQ((*cameras)[0].formats, (std::vector<std::string>{"YUYV", "GREY"}));
}

TEST_F(V4l2EmulatedTest, AnUnknownSerialIsNotFound) {
  attach({});
  const auto camera = openV4l2Camera("NOSUCH");
  ASSERT_FALSE(camera);
  EXPECT_EQ(camera.error().code, ErrorCode::NotFound);
}

TEST_F(V4l2EmulatedTest, NegotiatesAndSetsTheControls) {
  EmulatedCameraSpec spec;
  spec.formats = {"YUYV", "Y16 "};
  auto& emulated = attach(spec);
  auto camera = open(emulated.nodePath());
  ASSERT_TRUE(camera);
  ASSERT_TRUE(camera->start(settings(320, 240)));
  EXPECT_EQ(emulated.negotiatedFormat(), "Y16  320x240");
  EXPECT_EQ(emulated.control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(emulated.control(V4L2_CID_EXPOSURE_ABSOLUTE), 50);
  EXPECT_EQ(emulated.control(V4L2_CID_GAIN), 12);
  EXPECT_EQ(emulated.control(EmulatedCamera::kTriggerModeId), 1);
  EXPECT_TRUE(emulated.streaming());
  camera->stop();
  EXPECT_FALSE(emulated.streaming());
}

TEST_F(V4l2EmulatedTest, RefusesASizeTheCameraDoesNotHave) {
  EmulatedCameraSpec spec;
  spec.sizes = {{640, 480}};
  auto& emulated = attach(spec);
  auto camera = open(emulated.nodePath());
  ASSERT_TRUE(camera);
  const auto start = camera->start(settings(1280, 720));
  ASSERT_FALSE(start);
  EXPECT_NE(start.error().message.find("640x480"), std::string::npos) << start.error().message;
  EXPECT_NE(start.error().message.find("1280x720"), std::string::npos) << start.error().message;
}

class V4l2EmulatedFormatTest : public V4l2EmulatedTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(V4l2EmulatedFormatTest, StreamsFramesWhosePixelsCarryTheirSequenceWithTheDriversTimestamps) {
  constexpr int kWidth = 640;
  constexpr int kHeight = 480;
  constexpr std::uint32_t kFrames = 120;
  EmulatedCameraSpec spec;
  spec.formats = {GetParam()};
  auto& emulated = attach(spec);
  emulated.setFrameSource([](std::uint32_t sequence) { return sequencePattern(kWidth, kHeight, sequence); });
  auto camera = open(emulated.byIdPath());
  ASSERT_TRUE(camera);
  ASSERT_TRUE(camera->start(settings(kWidth, kHeight)));

  const Microseconds begin = SteadyClock().now();
  Microseconds previous{0};
  for (std::uint32_t n = 0; n < kFrames; ++n) {
    const auto frame = camera->waitFrame(kWait);
    ASSERT_TRUE(frame) << frame.error().message;
    ASSERT_EQ(frame->sequence, n);
    ASSERT_EQ(frame->image, sequencePattern(kWidth, kHeight, n)) << "frame " << n;
    EXPECT_GE(frame->timestamp, std::max(begin, previous));
    EXPECT_LE(frame->timestamp, SteadyClock().now());
    previous = frame->timestamp;
  }
  const double seconds = static_cast<double>((SteadyClock().now() - begin).count()) / 1e6;
  std::printf("%s %dx%d: %u frames in %.3f s, %.0f frames/s\n", GetParam(), kWidth, kHeight, kFrames, seconds,
              kFrames / seconds);
  camera->stop();
  EXPECT_EQ(emulated.framesDelivered(), kFrames);
}

INSTANTIATE_TEST_SUITE_P(Formats, V4l2EmulatedFormatTest, ::testing::Values("GREY", "Y16 ", "YUYV"));

TEST_F(V4l2EmulatedTest, ACameraThatStopsDeliveringTimesOut) {
  auto& emulated = attach({});
  emulated.setFrameSource([](std::uint32_t sequence) { return sequencePattern(64, 48, sequence); });
  auto camera = open(emulated.nodePath());
  ASSERT_TRUE(camera);
  ASSERT_TRUE(camera->start(settings(64, 48)));
  ASSERT_TRUE(camera->waitFrame(kWait));
  emulated.stopDelivering(true);
  const Microseconds begin = SteadyClock().now();
  const auto frame = camera->waitFrame(Microseconds(50'000));
  ASSERT_FALSE(frame);
  EXPECT_EQ(frame.error().code, ErrorCode::Timeout);
  EXPECT_GE(SteadyClock().now() - begin, Microseconds(50'000));
  EXPECT_NE(frame.error().message.find("/dev/video0"), std::string::npos) << frame.error().message;
  emulated.stopDelivering(false);
  EXPECT_TRUE(camera->waitFrame(kWait));
}

TEST_F(V4l2EmulatedTest, InExternalTriggerModeEachFrameWaitsForItsEdge) {
  auto& emulated = attach({});
  emulated.setFrameSource([](std::uint32_t sequence) { return sequencePattern(64, 48, sequence); });
  std::atomic<std::uint32_t> edges{5};  // edges before the stream began do not count
  emulated.connectTrigger([&] { return edges.load(); });
  auto camera = open(emulated.nodePath());
  ASSERT_TRUE(camera);
  ASSERT_TRUE(camera->start(settings(64, 48)));
  EXPECT_EQ(camera->waitFrame(Microseconds(20'000)).error().code, ErrorCode::Timeout);
  edges = 7;
  for (std::uint32_t sequence = 0; sequence < 2; ++sequence) {
    auto frame = camera->waitFrame(kWait);
    ASSERT_TRUE(frame) << frame.error().message;
    EXPECT_EQ(frame->sequence, sequence);
  }
  EXPECT_EQ(camera->waitFrame(Microseconds(20'000)).error().code, ErrorCode::Timeout);
  // Free-running, it does not wait for the line.
  auto freeRunning = settings(64, 48);
  freeRunning.externalTrigger = false;
  ASSERT_TRUE(camera->start(freeRunning));
  EXPECT_TRUE(camera->waitFrame(kWait));
}

TEST_F(V4l2EmulatedTest, AnEioIsRecoveredOnceAndTwiceInARowIsAnIoError) {
  auto& emulated = attach({});
  emulated.setFrameSource([](std::uint32_t sequence) { return sequencePattern(64, 48, sequence); });
  auto camera = open(emulated.nodePath());
  ASSERT_TRUE(camera);
  ASSERT_TRUE(camera->start(settings(64, 48)));
  emulated.failDequeuesWithEio(1);
  const auto recovered = camera->waitFrame(kWait);
  ASSERT_TRUE(recovered) << recovered.error().message;
  EXPECT_EQ(recovered->image, sequencePattern(64, 48, recovered->sequence));
  emulated.failDequeuesWithEio(2);
  const auto failed = camera->waitFrame(kWait);
  ASSERT_FALSE(failed);
  EXPECT_EQ(failed.error().code, ErrorCode::Io);
}

TEST_F(V4l2EmulatedTest, AnUnplugIsDisconnectedAndStopIsHarmless) {
  auto& emulated = attach({});
  emulated.setFrameSource([](std::uint32_t sequence) { return sequencePattern(64, 48, sequence); });
  auto camera = open(emulated.nodePath());
  ASSERT_TRUE(camera);
  ASSERT_TRUE(camera->start(settings(64, 48)));
  ASSERT_TRUE(camera->waitFrame(kWait));
  emulated.unplug();
  const auto frame = camera->waitFrame(kWait);
  ASSERT_FALSE(frame);
  EXPECT_EQ(frame.error().code, ErrorCode::Disconnected);
  camera->stop();
  camera.reset();
}

TEST_F(V4l2EmulatedTest, SeveralCamerasOnOneTestbedEachServeTheirOwnFrames) {
  std::vector<std::unique_ptr<Camera>> opened;
  for (int index = 0; index < 3; ++index) {
    EmulatedCameraSpec spec;
    spec.index = index;
    spec.serial = "SN" + std::to_string(100 + index);
    auto& emulated = attach(spec);
    emulated.queueFrames({GrayImage(32, 24, static_cast<std::uint8_t>(10 * index))});
  }
  const auto cameras = listV4l2Cameras();
  ASSERT_TRUE(cameras);
  ASSERT_EQ(cameras->size(), 3u);
  for (int index = 0; index < 3; ++index) {
    auto camera = open("SN" + std::to_string(100 + index));
    ASSERT_TRUE(camera);
    EXPECT_EQ(camera->identity().busInfo, "usb-0000:00:14.0-" + std::to_string(index + 1));
    ASSERT_TRUE(camera->start(settings(32, 24)));
    const auto frame = camera->waitFrame(kWait);
    ASSERT_TRUE(frame) << frame.error().message;
    EXPECT_EQ(frame->image, GrayImage(32, 24, static_cast<std::uint8_t>(10 * index)));
  }
}

}  // namespace
}  // namespace scanstation
