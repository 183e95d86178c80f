#pragma once
// docs/head-controller-protocol.md in code: the request numbers, the encoding of each request's
// setup stage and the decoding of the identity and the status report (little-endian).

#include <cstdint>
#include <span>
#include <string>

#include "scanstation/common/error.hpp"
#include "scanstation/drivers/head_controller.hpp"
#include "scanstation/drivers/usb/usb_transport.hpp"

namespace scanstation::head_protocol {

inline constexpr int kVersion = 1;
inline constexpr std::uint8_t kVendorIn = 0xC0;   // vendor, device, IN
inline constexpr std::uint8_t kVendorOut = 0x40;  // vendor, device, OUT
inline constexpr std::uint8_t kStatusEndpoint = 0x81;
inline constexpr int kInterface = 0;
inline constexpr std::size_t kIdentitySize = 32;
inline constexpr std::size_t kStatusReportSize = 16;
inline constexpr std::uint8_t kStatusReportId = 0x53;  // 'S'

enum class Request : std::uint8_t {
  Identify = 0x01,
  SelectPattern = 0x02,
  Projector = 0x03,
  ExposureSync = 0x04,
  GetStatus = 0x05,
  ClearFaults = 0x06,
};

// The request's name as the protocol document writes it ("SELECT_PATTERN"), or "request 0x2a".
std::string requestName(std::uint8_t request);

// The setup stage of each request; the values are checked against the protocol's ranges
// first (InvalidInput naming the value and its range).
ControlSetup identify();
Result<ControlSetup> selectPattern(int index);
Result<ControlSetup> projector(int intensityPerMille);
// The exposure is sent in units of 10 us (the controller's resolution), rounded to the nearest.
Result<ControlSetup> exposureSync(int exposureUs, int strobeDelayUs);
ControlSetup getStatus();
ControlSetup clearFaults(std::uint16_t faults);

// The 32-byte identity. Wrong length: Corrupt; a protocol version other than kVersion:
// Unsupported, naming both.
Result<ControllerIdentity> decodeIdentity(std::span<const std::uint8_t> bytes);
// The 16-byte status report (GET_STATUS and EP 0x81). Wrong length or report id: Corrupt.
Result<ControllerStatus> decodeStatusReport(std::span<const std::uint8_t> bytes);

}  // namespace scanstation::head_protocol
