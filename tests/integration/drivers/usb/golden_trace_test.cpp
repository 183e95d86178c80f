// The protocol byte for byte: the committed trace of a session, turned into a usbmon capture
// and replayed by umockdev's strict pcap replay under the real libusb code path. A URB that
// does not match the trace is never completed, so the driver's request times out.

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <sstream>

#include "emulated_head_controller.hpp"
#include "scanstation/drivers/usb/usb_head_controller_bus.hpp"
#include "usbmon_trace.hpp"

namespace scanstation {
namespace {

const emulated::HeadControllerSpec kSpec{"TC2-H04", 1, 2, 4, 1280, 800, 1};

std::string readTrace() {
  std::ifstream file(std::string(SCANSTATION_SOURCE_DIR) + "/tests/integration/drivers/usb/traces/capture_session.trace");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

// The session of the trace, through the public API: the first failure it meets, if any.
Status runSession(HeadControllerBus& bus, ControllerStatus& reported) {
  std::mutex mutex;
  std::condition_variable arrived;
  bool gotReport = false;
  bus.setStatusHandler([&](const std::string&, const ControllerStatus& status) {
    std::lock_guard lock(mutex);
    reported = status;
    gotReport = true;
    arrived.notify_all();
  });
  // The handler refers to this call's locals: it goes with them, whichever way the call ends.
  struct ForgetHandler {
    HeadControllerBus& bus;
    ~ForgetHandler() { bus.setStatusHandler({}); }
  } forget{bus};
  auto controller = bus.controller(kSpec.serial);
  if (!controller) return fail(controller.error());
  HeadController& head = **controller;
  auto identity = head.identify();
  if (!identity) return fail(identity.error());
  if (auto ok = head.setExposureSync(8000, 250); !ok) return ok;
  if (auto ok = head.setProjector(1000); !ok) return ok;
  for (int i = 0; i < identity->patternCount; ++i)
    if (auto ok = head.selectPattern(i); !ok) return ok;
  if (auto refused = head.selectPattern(identity->patternCount); refused || refused.error().code != ErrorCode::Device)
    return fail(ErrorCode::InvalidState, "SELECT_PATTERN beyond the pattern count was not refused with a STALL");
  auto status = head.status();
  if (!status) return fail(status.error());
  if (status->intensityPerMille != 1000 || status->pattern != 3)
    return fail(ErrorCode::InvalidState, "GET_STATUS decoded wrong");
  if (auto ok = head.clearFaults(0x0008); !ok) return ok;
  if (auto ok = head.setProjector(0); !ok) return ok;
  std::unique_lock lock(mutex);
  if (!arrived.wait_for(lock, std::chrono::seconds(5), [&] { return gotReport; }))
    return fail(ErrorCode::Timeout, "no status report on EP 0x81");
  return {};
}

class GoldenTrace : public testing::Test {
 protected:
  void TearDown() override { g_object_unref(testbed_); }

  // Puts the device and the capture of `trace` into the testbed; then opens the bus.
  Result<std::unique_ptr<HeadControllerBus>> replay(const std::string& trace) {
    auto syspath = emulated::addHeadControllerDevice(testbed_, kSpec);
    if (!syspath) return fail(syspath.error());
    auto capture = emulated::usbmonCaptureFromTrace(trace, kSpec.busNumber, kSpec.deviceNumber);
    if (!capture) return fail(capture.error());
    gchar* root = umockdev_testbed_get_root_dir(testbed_);
    const std::string pcap = std::string(root) + "/capture_session.pcap";
    g_free(root);
    std::ofstream(pcap, std::ios::binary).write(reinterpret_cast<const char*>(capture->data()),
                                                static_cast<std::streamsize>(capture->size()));
    GError* error = nullptr;
    if (!umockdev_testbed_load_pcap(testbed_, syspath->c_str(), pcap.c_str(), &error)) {
      const std::string message = error->message;
      g_clear_error(&error);
      return fail(ErrorCode::Io, "umockdev cannot replay " + pcap + ": " + message);
    }
    return openUsbHeadControllerBus();
  }

  UMockdevTestbed* testbed_ = umockdev_testbed_new();
};

TEST_F(GoldenTrace, TheDriverSpeaksTheCommittedSessionByteForByte) {
  auto bus = replay(readTrace());
  ASSERT_TRUE(bus) << bus.error().message;
  EXPECT_EQ(*(*bus)->list(), std::vector<std::string>{"TC2-H04"});
  ControllerStatus reported;
  auto session = runSession(**bus, reported);
  ASSERT_TRUE(session) << session.error().message;
  EXPECT_EQ(reported.sequence, 6);
  EXPECT_EQ(reported.intensityPerMille, 0);
  EXPECT_DOUBLE_EQ(reported.temperatureC, 31.5);
}

TEST_F(GoldenTrace, AWrongByteIsCaught) {
  std::string trace = readTrace();
  // The trace now expects SELECT_PATTERN 5 where the driver sends 2.
  const std::string sent = "control 40 02 0002 0000 0000";
  ASSERT_NE(trace.find(sent), std::string::npos);
  trace.replace(trace.find(sent), sent.size(), "control 40 02 0005 0000 0000");
  auto bus = replay(trace);
  ASSERT_TRUE(bus) << bus.error().message;
  ControllerStatus reported;
  auto session = runSession(**bus, reported);
  ASSERT_FALSE(session);
  EXPECT_EQ(session.error().code, ErrorCode::Timeout);
  EXPECT_NE(session.error().message.find("SELECT_PATTERN (wValue 2,"), std::string::npos) << session.error().message;
}

TEST_F(GoldenTrace, AnUnreadableTraceLineIsNamed) {
  auto capture = emulated::usbmonCaptureFromTrace("# fine\ncontrol 40 02 zz 0000 0000 -> ok\n", 1, 2);
  ASSERT_FALSE(capture);
  EXPECT_NE(capture.error().message.find("trace line 2"), std::string::npos) << capture.error().message;
}

}  // namespace
}  // namespace scanstation
