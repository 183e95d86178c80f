// The head controller's protocol (docs/head-controller-protocol.md) above an in-memory
// transport: the bytes of every request, the decoding of the identity and the status report,
// and what each kind of transfer failure becomes.

#include <gtest/gtest.h>

#include <deque>
#include <memory>

#include "scanstation/drivers/usb/head_controller_protocol.hpp"
#include "scanstation/drivers/usb/usb_head_controller.hpp"

namespace scanstation {
namespace {

using Bytes = std::vector<std::uint8_t>;
using Kind = TransferFailure::Kind;

// Answers each transfer with the next scripted outcome (a failure, or bytes for an IN
// request); with none left, an OUT succeeds and an IN returns `standingReply`.
class FakeTransport final : public UsbTransport {
 public:
  std::vector<ControlSetup> sent;
  std::deque<TransferResult<Bytes>> script;
  Bytes standingReply;

  TransferResult<Bytes> controlIn(const ControlSetup& setup, std::chrono::milliseconds timeout) override {
    EXPECT_EQ(timeout, std::chrono::milliseconds(100));
    return next(setup);
  }
  TransferResult<void> controlOut(const ControlSetup& setup, std::chrono::milliseconds timeout) override {
    EXPECT_EQ(timeout, std::chrono::milliseconds(100));
    auto outcome = next(setup);
    if (!outcome) return std::unexpected(outcome.error());
    return {};
  }

 private:
  TransferResult<Bytes> next(const ControlSetup& setup) {
    sent.push_back(setup);
    if (script.empty()) return standingReply;
    auto outcome = std::move(script.front());
    script.pop_front();
    return outcome;
  }
};

std::unexpected<TransferFailure> failure(Kind kind) { return std::unexpected(TransferFailure{kind, "LIBUSB_ERROR_X"}); }

Bytes identityBytes(std::uint8_t version = 1, const std::string& serial = "TC2-H04") {
  Bytes bytes(32, 0);
  bytes[0] = version;
  bytes[1] = 2;  // firmware 2.7
  bytes[2] = 7;
  bytes[4] = 0x1F;  // capabilities 0x0000001F
  bytes[8] = 0x17;  // 23 patterns
  bytes[10] = 0x00;  // 1280 = 0x0500
  bytes[11] = 0x05;
  bytes[12] = 0x20;  // 800 = 0x0320
  bytes[13] = 0x03;
  for (std::size_t i = 0; i < serial.size(); ++i) bytes[16 + i] = static_cast<std::uint8_t>(serial[i]);
  return bytes;
}

Bytes statusBytes() {
  // sequence 9, -12.34 C (0xFB2E), faults 0x8041 (bits 0, 6 unknown, 15), pattern 258,
  // intensity 750, 0x01020304 trigger edges.
  return {0x53, 0x09, 0x2E, 0xFB, 0x41, 0x80, 0x02, 0x01, 0xEE, 0x02, 0x04, 0x03, 0x02, 0x01, 0x00, 0x00};
}

struct Connected {
  std::shared_ptr<FakeTransport> transport = std::make_shared<FakeTransport>();
  UsbHeadController controller{"TC2-H04"};
  Connected() { EXPECT_TRUE(controller.attach(transport)); }
};

TEST(UsbHeadControllerProtocol, EncodesEveryRequestAsTheDocumentSays) {
  using head_protocol::Request;
  auto expect = [](const ControlSetup& setup, std::uint8_t type, Request request, std::uint16_t value,
                   std::uint16_t index, std::uint16_t length) {
    EXPECT_EQ(setup, (ControlSetup{type, static_cast<std::uint8_t>(request), value, index, length}))
        << head_protocol::requestName(setup.request);
  };
  expect(head_protocol::identify(), 0xC0, Request::Identify, 0, 0, 32);
  expect(*head_protocol::selectPattern(22), 0x40, Request::SelectPattern, 22, 0, 0);
  expect(*head_protocol::projector(1000), 0x40, Request::Projector, 1000, 0, 0);
  expect(*head_protocol::projector(0), 0x40, Request::Projector, 0, 0, 0);
  expect(*head_protocol::exposureSync(8000, 250), 0x40, Request::ExposureSync, 800, 250, 0);
  expect(head_protocol::getStatus(), 0xC0, Request::GetStatus, 0, 0, 16);
  expect(head_protocol::clearFaults(0x8021), 0x40, Request::ClearFaults, 0x8021, 0, 0);
  EXPECT_EQ(head_protocol::requestName(0x2A), "request 0x2a");
}

TEST(UsbHeadControllerProtocol, ExposureIsSentInTensOfMicrosecondsRoundedToTheNearest) {
  EXPECT_EQ(head_protocol::exposureSync(8004, 0)->value, 800);
  EXPECT_EQ(head_protocol::exposureSync(8005, 0)->value, 801);
  EXPECT_EQ(head_protocol::exposureSync(655'350, 10'000)->value, 65535);
  EXPECT_EQ(head_protocol::exposureSync(655'350, 10'000)->index, 10000);
}

TEST(UsbHeadControllerProtocol, ValuesOutsideTheProtocolAreRefusedBeforeAnythingIsSent) {
  Connected head;
  for (const Status& refused : {head.controller.setProjector(1001), head.controller.setProjector(-1),
                                head.controller.selectPattern(-1), head.controller.selectPattern(65536),
                                head.controller.setExposureSync(4, 0), head.controller.setExposureSync(655'355, 0),
                                head.controller.setExposureSync(1000, 10'001)}) {
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, ErrorCode::InvalidInput);
    EXPECT_NE(refused.error().message.find("TC2-H04"), std::string::npos) << refused.error().message;
  }
  EXPECT_TRUE(head.transport->sent.empty());
  const auto message = head.controller.setProjector(1001).error().message;
  EXPECT_NE(message.find("1001"), std::string::npos) << message;
  EXPECT_NE(message.find("0-1000"), std::string::npos) << message;
}

TEST(UsbHeadControllerProtocol, DecodesTheIdentityLittleEndian) {
  auto identity = head_protocol::decodeIdentity(identityBytes());
  ASSERT_TRUE(identity) << identity.error().message;
  EXPECT_EQ(identity->protocolVersion, 1);
  EXPECT_EQ(identity->firmwareMajor, 2);
  EXPECT_EQ(identity->firmwareMinor, 7);
  EXPECT_EQ(identity->capabilities, 0x1Fu);
  EXPECT_EQ(identity->patternCount, 23);
  EXPECT_EQ(identity->projectorWidth, 1280);
  EXPECT_EQ(identity->projectorHeight, 800);
  EXPECT_EQ(identity->serial, "TC2-H04");
  // A serial that fills all 16 bytes has no NUL.
  EXPECT_EQ(head_protocol::decodeIdentity(identityBytes(1, "ABCDEFGHIJKLMNOP"))->serial, "ABCDEFGHIJKLMNOP");
}

TEST(UsbHeadControllerProtocol, RefusesAnotherProtocolVersionNamingBoth) {
  auto identity = head_protocol::decodeIdentity(identityBytes(2));
  ASSERT_FALSE(identity);
  EXPECT_EQ(identity.error().code, ErrorCode::Unsupported);
  EXPECT_NE(identity.error().message.find("version 2"), std::string::npos) << identity.error().message;
  EXPECT_NE(identity.error().message.find("version 1"), std::string::npos) << identity.error().message;
}

TEST(UsbHeadControllerProtocol, AShortIdentityIsCorrupt) {
  Bytes bytes = identityBytes();
  bytes.resize(31);
  auto identity = head_protocol::decodeIdentity(bytes);
  ASSERT_FALSE(identity);
  EXPECT_EQ(identity.error().code, ErrorCode::Corrupt);
  EXPECT_NE(identity.error().message.find("31 bytes"), std::string::npos) << identity.error().message;
}

TEST(UsbHeadControllerProtocol, DecodesAStatusReportWithANegativeTemperatureAndUnknownFaultBits) {
  auto status = head_protocol::decodeStatusReport(statusBytes());
  ASSERT_TRUE(status) << status.error().message;
  EXPECT_EQ(status->sequence, 9);
  EXPECT_DOUBLE_EQ(status->temperatureC, -12.34);
  EXPECT_EQ(status->faults, 0x8041);
  EXPECT_EQ(status->pattern, 258);
  EXPECT_EQ(status->intensityPerMille, 750);
  EXPECT_EQ(status->triggerEdges, 0x01020304u);
  EXPECT_EQ(faultNames(status->faults),
            (std::vector<std::string>{"over temperature", "controller internal error", "unknown fault bit 6"}));
}

TEST(UsbHeadControllerProtocol, AShortOrMislabelledStatusReportIsCorrupt) {
  Bytes shortReport = statusBytes();
  shortReport.pop_back();
  auto shortStatus = head_protocol::decodeStatusReport(shortReport);
  ASSERT_FALSE(shortStatus);
  EXPECT_EQ(shortStatus.error().code, ErrorCode::Corrupt);
  EXPECT_NE(shortStatus.error().message.find("15 bytes"), std::string::npos) << shortStatus.error().message;
  Bytes mislabelled = statusBytes();
  mislabelled[0] = 0x54;
  auto badId = head_protocol::decodeStatusReport(mislabelled);
  ASSERT_FALSE(badId);
  EXPECT_EQ(badId.error().code, ErrorCode::Corrupt);
  EXPECT_NE(badId.error().message.find("0x54"), std::string::npos) << badId.error().message;
}

TEST(UsbHeadController, SendsEachRequestThroughTheTransport) {
  Connected head;
  ASSERT_TRUE(head.controller.setExposureSync(8000, 250));
  ASSERT_TRUE(head.controller.setProjector(600));
  ASSERT_TRUE(head.controller.selectPattern(3));
  ASSERT_TRUE(head.controller.clearFaults(0x0008));
  EXPECT_EQ(head.transport->sent, (std::vector<ControlSetup>{{0x40, 0x04, 800, 250, 0},
                                                             {0x40, 0x03, 600, 0, 0},
                                                             {0x40, 0x02, 3, 0, 0},
                                                             {0x40, 0x06, 8, 0, 0}}));
  head.transport->standingReply = identityBytes();
  auto identity = head.controller.identify();
  ASSERT_TRUE(identity) << identity.error().message;
  EXPECT_EQ(identity->patternCount, 23);
  head.transport->standingReply = statusBytes();
  auto status = head.controller.status();
  ASSERT_TRUE(status) << status.error().message;
  EXPECT_EQ(status->intensityPerMille, 750);
}

TEST(UsbHeadController, RetriesATimeoutAndSucceedsOnTheThirdTry) {
  Connected head;
  head.transport->script = {failure(Kind::Timeout), failure(Kind::Timeout)};
  EXPECT_TRUE(head.controller.selectPattern(5));
  ASSERT_EQ(head.transport->sent.size(), 3u);
  for (const auto& setup : head.transport->sent) EXPECT_EQ(setup, (ControlSetup{0x40, 0x02, 5, 0, 0}));
}

TEST(UsbHeadController, FailsWithTimeoutAfterThreeTriesNamingRequestValueAndSerial) {
  Connected head;
  head.transport->script = {failure(Kind::Timeout), failure(Kind::Timeout), failure(Kind::Timeout),
                            failure(Kind::Timeout)};
  auto sent = head.controller.setProjector(400);
  ASSERT_FALSE(sent);
  EXPECT_EQ(sent.error().code, ErrorCode::Timeout);
  EXPECT_EQ(head.transport->sent.size(), 3u);
  for (const char* part : {"PROJECTOR", "400", "TC2-H04", "3 tries"})
    EXPECT_NE(sent.error().message.find(part), std::string::npos) << part << " in " << sent.error().message;
  EXPECT_TRUE(head.controller.connected());
}

TEST(UsbHeadController, AStallIsARefusalAndIsNeverRetried) {
  Connected head;
  head.transport->script = {failure(Kind::Stall)};
  auto sent = head.controller.selectPattern(23);
  ASSERT_FALSE(sent);
  EXPECT_EQ(sent.error().code, ErrorCode::Device);
  EXPECT_EQ(head.transport->sent.size(), 1u);
  for (const char* part : {"SELECT_PATTERN", "23", "TC2-H04", "refused"})
    EXPECT_NE(sent.error().message.find(part), std::string::npos) << part << " in " << sent.error().message;
}

TEST(UsbHeadController, AnotherTransferErrorIsAnIoErrorWithWhatLibusbSaid) {
  Connected head;
  head.transport->script = {failure(Kind::Other)};
  auto sent = head.controller.clearFaults(1);
  ASSERT_FALSE(sent);
  EXPECT_EQ(sent.error().code, ErrorCode::Io);
  EXPECT_NE(sent.error().message.find("LIBUSB_ERROR_X"), std::string::npos) << sent.error().message;
  EXPECT_EQ(head.transport->sent.size(), 1u);
}

TEST(UsbHeadController, ADeviceGoneMidRequestIsDisconnectedAndStaysSo) {
  Connected head;
  head.transport->script = {failure(Kind::Timeout), failure(Kind::NoDevice)};
  auto sent = head.controller.selectPattern(1);
  ASSERT_FALSE(sent);
  EXPECT_EQ(sent.error().code, ErrorCode::Disconnected);
  EXPECT_FALSE(head.controller.connected());
  EXPECT_EQ(head.transport->sent.size(), 2u);
  auto next = head.controller.status();
  ASSERT_FALSE(next);
  EXPECT_EQ(next.error().code, ErrorCode::Disconnected);
  EXPECT_NE(next.error().message.find("left the bus during SELECT_PATTERN"), std::string::npos)
      << next.error().message;
  EXPECT_EQ(head.transport->sent.size(), 2u);
}

TEST(UsbHeadController, ANeverSeenControllerIsDisconnected) {
  UsbHeadController controller("TC2-H09");
  EXPECT_FALSE(controller.connected());
  auto identity = controller.identify();
  ASSERT_FALSE(identity);
  EXPECT_EQ(identity.error().code, ErrorCode::Disconnected);
  EXPECT_NE(identity.error().message.find("TC2-H09"), std::string::npos) << identity.error().message;
}

TEST(UsbHeadController, RefusesAnIdentityOfAnotherVersionOrSerialOrTruncated) {
  Connected head;
  head.transport->script = {identityBytes(3), identityBytes(1, "TC2-H05"), Bytes(12, 1)};
  EXPECT_EQ(head.controller.identify().error().code, ErrorCode::Unsupported);
  auto otherSerial = head.controller.identify();
  EXPECT_EQ(otherSerial.error().code, ErrorCode::Corrupt);
  EXPECT_NE(otherSerial.error().message.find("TC2-H05"), std::string::npos) << otherSerial.error().message;
  auto truncated = head.controller.identify();
  EXPECT_EQ(truncated.error().code, ErrorCode::Corrupt);
  EXPECT_NE(truncated.error().message.find("12 bytes"), std::string::npos) << truncated.error().message;
}

TEST(UsbHeadController, AReturningControllerIsIdentifiedAndGivenItsConfigurationAgain) {
  Connected head;
  EXPECT_TRUE(head.transport->sent.empty()) << "a first arrival sends nothing";
  ASSERT_TRUE(head.controller.setExposureSync(8000, 250));
  ASSERT_TRUE(head.controller.setExposureSync(6000, 100));
  ASSERT_TRUE(head.controller.setProjector(800));
  head.controller.detach("it left the bus");
  EXPECT_FALSE(head.controller.connected());
  EXPECT_EQ(head.controller.setProjector(0).error().code, ErrorCode::Disconnected);

  auto again = std::make_shared<FakeTransport>();
  again->script = {identityBytes()};
  ASSERT_TRUE(head.controller.attach(again));
  EXPECT_TRUE(head.controller.connected());
  EXPECT_EQ(again->sent, (std::vector<ControlSetup>{head_protocol::identify(),
                                                    {0x40, 0x04, 600, 100, 0},
                                                    {0x40, 0x03, 0, 0, 0}}));
}

TEST(UsbHeadController, AReturningControllerWithoutExposureIsOnlyTurnedOff) {
  Connected head;
  head.controller.detach("it left the bus");
  auto again = std::make_shared<FakeTransport>();
  again->script = {identityBytes()};
  ASSERT_TRUE(head.controller.attach(again));
  EXPECT_EQ(again->sent, (std::vector<ControlSetup>{head_protocol::identify(), {0x40, 0x03, 0, 0, 0}}));
}

TEST(UsbHeadController, AReturningControllerThatFailsItsIdentityStaysDisconnected) {
  Connected head;
  head.controller.detach("it left the bus");
  auto again = std::make_shared<FakeTransport>();
  again->script = {identityBytes(2)};
  auto attached = head.controller.attach(again);
  ASSERT_FALSE(attached);
  EXPECT_EQ(attached.error().code, ErrorCode::Unsupported);
  EXPECT_FALSE(head.controller.connected());
  auto next = head.controller.selectPattern(0);
  EXPECT_EQ(next.error().code, ErrorCode::Disconnected);
  EXPECT_NE(next.error().message.find("version 2"), std::string::npos) << next.error().message;
}

}  // namespace
}  // namespace scanstation
