// The USB head controllers through the real libusb code path (usbdevfs ioctls, udev hotplug),
// against the emulated controller. Timeouts here are real: the protocol's 3 x 100 ms.

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

#include "emulated_head_controller.hpp"
#include "scanstation/drivers/usb/usb_head_controller_bus.hpp"

namespace scanstation {
namespace {

using emulated::EmulatedHeadController;
using Clock = std::chrono::steady_clock;

// Waits for something the bus's thread does; the bound only keeps a broken build from hanging.
class Events {
 public:
  void push(std::string event) {
    std::lock_guard lock(mutex_);
    events_.push_back(std::move(event));
    changed_.notify_all();
  }
  bool waitFor(const std::string& event) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(5), [&] {
      return std::find(events_.begin(), events_.end(), event) != events_.end();
    });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::string> events_;
};

class UsbEmulated : public testing::Test {
 protected:
  void SetUp() override {
    auto head = EmulatedHeadController::add(testbed_, {"TC2-H04", 1, 2, 23, 1280, 800, 1});
    ASSERT_TRUE(head) << head.error().message;
    head_ = std::move(*head);
    // The testbed and its devices exist before libusb starts (facts §1c).
    auto bus = openUsbHeadControllerBus();
    ASSERT_TRUE(bus) << bus.error().message;
    bus_ = std::move(*bus);
    bus_->setHotplugHandler([this](const HeadControllerBus::Arrival& arrival) {
      hotplug_.push((arrival.arrived ? "arrived " : "left ") + arrival.serial);
    });
    auto controller = bus_->controller("TC2-H04");
    ASSERT_TRUE(controller) << controller.error().message;
    controller_ = *controller;
  }
  void TearDown() override {
    bus_.reset();
    head_.reset();
    g_object_unref(testbed_);
  }

  std::vector<std::uint8_t> protocolRequestNumbers() const {
    std::vector<std::uint8_t> numbers;
    for (const auto& request : head_->protocolRequests()) numbers.push_back(request.request);
    return numbers;
  }

  UMockdevTestbed* testbed_ = umockdev_testbed_new();
  std::unique_ptr<EmulatedHeadController> head_;
  std::unique_ptr<HeadControllerBus> bus_;
  std::shared_ptr<HeadController> controller_;
  Events hotplug_;
};

TEST_F(UsbEmulated, FindsTheControllerByItsIdsAndReadsItsSerial) {
  EXPECT_EQ(*bus_->list(), std::vector<std::string>{"TC2-H04"});
  EXPECT_TRUE(controller_->connected());
  auto absent = bus_->controller("TC2-H11");
  ASSERT_TRUE(absent);
  EXPECT_FALSE((*absent)->connected());
  EXPECT_EQ((*absent)->identify().error().code, ErrorCode::Disconnected);
  EXPECT_EQ(bus_->controller("").error().code, ErrorCode::InvalidInput);
  // The serial came from the string descriptors, read through libusb.
  bool readSerial = false;
  for (const auto& request : head_->requests())
    readSerial |= request.requestType == 0x80 && request.request == 0x06 && request.value == 0x0303;
  EXPECT_TRUE(readSerial);
}

TEST_F(UsbEmulated, AnotherProductIdFindsNothing) {
  auto other = openUsbHeadControllerBus({0x1209, 0x0001});
  ASSERT_TRUE(other) << other.error().message;
  EXPECT_TRUE((*other)->list()->empty());
}

TEST_F(UsbEmulated, Identifies) {
  auto identity = controller_->identify();
  ASSERT_TRUE(identity) << identity.error().message;
  EXPECT_EQ(identity->protocolVersion, 1);
  EXPECT_EQ(identity->patternCount, 23);
  EXPECT_EQ(identity->projectorWidth, 1280);
  EXPECT_EQ(identity->projectorHeight, 800);
  EXPECT_EQ(identity->serial, "TC2-H04");
}

TEST_F(UsbEmulated, EachRequestReachesTheControllerWithItsValues) {
  ASSERT_TRUE(controller_->setExposureSync(8000, 250));
  ASSERT_TRUE(controller_->setProjector(600));
  ASSERT_TRUE(controller_->selectPattern(5));
  ASSERT_TRUE(controller_->clearFaults(0x0008));
  auto status = controller_->status();
  ASSERT_TRUE(status) << status.error().message;
  EXPECT_EQ(status->intensityPerMille, 600);
  EXPECT_EQ(status->pattern, 5);
  EXPECT_DOUBLE_EQ(status->temperatureC, 31.5);
  EXPECT_EQ(head_->exposure().exposureTensOfUs, 800);
  EXPECT_EQ(head_->exposure().strobeDelayUs, 250);
  EXPECT_EQ(head_->projector().intensityPerMille, 600);
  EXPECT_EQ(head_->projector().pattern, 5);
  EXPECT_EQ(protocolRequestNumbers(), (std::vector<std::uint8_t>{0x04, 0x03, 0x02, 0x06, 0x05}));
  const auto requests = head_->protocolRequests();
  EXPECT_EQ(requests[0].requestType, 0x40);
  EXPECT_EQ(requests[0].value, 800);
  EXPECT_EQ(requests[0].index, 250);
  EXPECT_EQ(requests[4].requestType, 0xC0);
  EXPECT_EQ(requests[4].length, 16);
}

TEST_F(UsbEmulated, TwoHundredRequestsInARowAllArriveInOrder) {
  constexpr int kRequests = 200;
  const auto start = Clock::now();
  for (int i = 0; i < kRequests; ++i) ASSERT_TRUE(controller_->selectPattern(i % 23));
  const double msPerRequest = std::chrono::duration<double, std::milli>(Clock::now() - start).count() / kRequests;
  std::printf("SELECT_PATTERN through libusb and umockdev: %.3f ms per request\n", msPerRequest);
  RecordProperty("ms_per_request", std::to_string(msPerRequest));
  const auto requests = head_->protocolRequests();
  ASSERT_EQ(requests.size(), static_cast<std::size_t>(kRequests));
  for (int i = 0; i < kRequests; ++i) EXPECT_EQ(requests[i].value, i % 23);
  EXPECT_EQ(head_->projector().pattern, (kRequests - 1) % 23);
}

TEST_F(UsbEmulated, AStalledRequestIsARefusalSentOnce) {
  auto refused = controller_->selectPattern(23);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::Device);
  EXPECT_NE(refused.error().message.find("SELECT_PATTERN (wValue 23"), std::string::npos) << refused.error().message;
  EXPECT_NE(refused.error().message.find("TC2-H04"), std::string::npos) << refused.error().message;
  ASSERT_EQ(head_->protocolRequests().size(), 1u);
  EXPECT_TRUE(head_->protocolRequests()[0].stalled);
  EXPECT_TRUE(controller_->connected());
  EXPECT_TRUE(controller_->selectPattern(22));
}

TEST_F(UsbEmulated, AControllerThatStopsAnsweringTimesOutAfterThreeTries) {
  head_->setAnswering(false);
  const auto start = Clock::now();
  auto sent = controller_->setProjector(300);
  const auto took = Clock::now() - start;
  ASSERT_FALSE(sent);
  EXPECT_EQ(sent.error().code, ErrorCode::Timeout);
  EXPECT_NE(sent.error().message.find("PROJECTOR (wValue 300"), std::string::npos) << sent.error().message;
  EXPECT_EQ(protocolRequestNumbers(), (std::vector<std::uint8_t>{0x03, 0x03, 0x03}));
  EXPECT_GE(took, std::chrono::milliseconds(300));
  head_->setAnswering(true);
  EXPECT_TRUE(controller_->setProjector(300));
  EXPECT_EQ(head_->projector().intensityPerMille, 300);
}

TEST_F(UsbEmulated, StatusReportsArriveOnTheInterruptEndpoint) {
  Events reports;
  bus_->setStatusHandler([&](const std::string& serial, const ControllerStatus& status) {
    reports.push(serial + " faults " + std::to_string(status.faults) + " temperature " +
                 std::to_string(static_cast<int>(status.temperatureC * 100)));
  });
  head_->setTemperature(-4.25);
  head_->setFaults(0x0011);
  EXPECT_TRUE(reports.waitFor("TC2-H04 faults 17 temperature -425"));
  ASSERT_TRUE(controller_->clearFaults(0x0001));  // a change sends a report
  EXPECT_TRUE(reports.waitFor("TC2-H04 faults 16 temperature -425"));
  bus_->setStatusHandler({});  // `reports` goes with this test
}

TEST_F(UsbEmulated, AnUnpluggedControllerComesBackWithItsConfiguration) {
  ASSERT_TRUE(controller_->setExposureSync(8000, 250));
  ASSERT_TRUE(controller_->setProjector(500));
  head_->unplug();
  ASSERT_TRUE(hotplug_.waitFor("left TC2-H04"));
  EXPECT_FALSE(controller_->connected());
  EXPECT_TRUE(bus_->list()->empty());
  auto whileAway = controller_->setProjector(500);
  ASSERT_FALSE(whileAway);
  EXPECT_EQ(whileAway.error().code, ErrorCode::Disconnected);

  const std::size_t before = head_->protocolRequests().size();
  head_->replug();
  ASSERT_TRUE(hotplug_.waitFor("arrived TC2-H04"));
  EXPECT_TRUE(controller_->connected());
  EXPECT_EQ(*bus_->list(), std::vector<std::string>{"TC2-H04"});
  const auto requests = head_->protocolRequests();
  ASSERT_EQ(requests.size(), before + 3);
  EXPECT_EQ(requests[before].request, 0x01);      // IDENTIFY
  EXPECT_EQ(requests[before + 1].request, 0x04);  // the last EXPOSURE_SYNC
  EXPECT_EQ(requests[before + 1].value, 800);
  EXPECT_EQ(requests[before + 1].index, 250);
  EXPECT_EQ(requests[before + 2].request, 0x03);  // PROJECTOR 0
  EXPECT_EQ(requests[before + 2].value, 0);
  EXPECT_EQ(head_->exposure().exposureTensOfUs, 800);
  EXPECT_TRUE(controller_->selectPattern(7));
  EXPECT_EQ(head_->projector().pattern, 7);
}

TEST_F(UsbEmulated, AControllerUnpluggedDuringARequestFailsItAsDisconnected) {
  head_->setAnswering(false);
  // Unplugs it once the request is in the controller's hands (held, unanswered), before the
  // first 100 ms try is over.
  std::size_t sentBeforeUnplug = 0;
  std::thread unplugger([&] {
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    while (head_->protocolRequests().empty() && Clock::now() < deadline) std::this_thread::yield();
    // On a loaded machine the first try may already have timed out and been retried.
    sentBeforeUnplug = head_->protocolRequests().size();
    head_->unplug();
  });
  auto sent = controller_->selectPattern(3);
  unplugger.join();
  ASSERT_FALSE(sent);
  EXPECT_EQ(sent.error().code, ErrorCode::Disconnected) << sent.error().message;
  EXPECT_EQ(head_->protocolRequests().size(), sentBeforeUnplug) << "not retried once unplugged";
  EXPECT_FALSE(controller_->connected());
  EXPECT_TRUE(hotplug_.waitFor("left TC2-H04"));
}

TEST_F(UsbEmulated, AControllerOutlivesItsBus) {
  bus_.reset();
  EXPECT_FALSE(controller_->connected());
  auto sent = controller_->setProjector(0);
  ASSERT_FALSE(sent);
  EXPECT_EQ(sent.error().code, ErrorCode::Disconnected);
  EXPECT_NE(sent.error().message.find("bus was closed"), std::string::npos) << sent.error().message;
}

}  // namespace
}  // namespace scanstation
