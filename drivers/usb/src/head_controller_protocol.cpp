#include "scanstation/drivers/usb/head_controller_protocol.hpp"

#include <cstdio>
#include <string_view>

namespace scanstation::head_protocol {
namespace {

std::uint16_t le16(std::span<const std::uint8_t> bytes, std::size_t offset) {
  return static_cast<std::uint16_t>(bytes[offset] | (bytes[offset + 1] << 8));
}

std::uint32_t le32(std::span<const std::uint8_t> bytes, std::size_t offset) {
  return static_cast<std::uint32_t>(le16(bytes, offset)) | (static_cast<std::uint32_t>(le16(bytes, offset + 2)) << 16);
}

ControlSetup out(Request request, std::uint16_t value, std::uint16_t index = 0) {
  return {kVendorOut, static_cast<std::uint8_t>(request), value, index, 0};
}

Status inRange(std::string_view what, int value, int low, int high, std::string_view unit) {
  if (value >= low && value <= high) return {};
  return fail(ErrorCode::InvalidInput, std::string(what) + " " + std::to_string(value) + " " + std::string(unit) +
                                           " is out of the protocol's range " + std::to_string(low) + "-" +
                                           std::to_string(high));
}

std::string hexByte(unsigned value) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%02x", value);
  return text;
}

}  // namespace

std::string requestName(std::uint8_t request) {
  switch (static_cast<Request>(request)) {
    case Request::Identify: return "IDENTIFY";
    case Request::SelectPattern: return "SELECT_PATTERN";
    case Request::Projector: return "PROJECTOR";
    case Request::ExposureSync: return "EXPOSURE_SYNC";
    case Request::GetStatus: return "GET_STATUS";
    case Request::ClearFaults: return "CLEAR_FAULTS";
  }
  return "request " + hexByte(request);
}

ControlSetup identify() {
  return {kVendorIn, static_cast<std::uint8_t>(Request::Identify), 0, 0, static_cast<std::uint16_t>(kIdentitySize)};
}

Result<ControlSetup> selectPattern(int index) {
  if (auto ok = inRange("pattern index", index, 0, 0xFFFF, "(SELECT_PATTERN)"); !ok) return fail(ok.error());
  return out(Request::SelectPattern, static_cast<std::uint16_t>(index));
}

Result<ControlSetup> projector(int intensityPerMille) {
  if (auto ok = inRange("projector intensity", intensityPerMille, 0, 1000, "per mille (PROJECTOR)"); !ok)
    return fail(ok.error());
  return out(Request::Projector, static_cast<std::uint16_t>(intensityPerMille));
}

Result<ControlSetup> exposureSync(int exposureUs, int strobeDelayUs) {
  if (auto ok = inRange("exposure", exposureUs, 5, 655'354, "us (EXPOSURE_SYNC, in units of 10 us)"); !ok)
    return fail(ok.error());
  if (auto ok = inRange("strobe delay", strobeDelayUs, 0, 10'000, "us (EXPOSURE_SYNC)"); !ok) return fail(ok.error());
  return out(Request::ExposureSync, static_cast<std::uint16_t>((exposureUs + 5) / 10),
             static_cast<std::uint16_t>(strobeDelayUs));
}

ControlSetup getStatus() {
  return {kVendorIn, static_cast<std::uint8_t>(Request::GetStatus), 0, 0, static_cast<std::uint16_t>(kStatusReportSize)};
}

ControlSetup clearFaults(std::uint16_t faults) { return out(Request::ClearFaults, faults); }

Result<ControllerIdentity> decodeIdentity(std::span<const std::uint8_t> bytes) {
  if (bytes.size() != kIdentitySize)
    return fail(ErrorCode::Corrupt, "IDENTIFY answered " + std::to_string(bytes.size()) + " bytes; the identity is " +
                                        std::to_string(kIdentitySize));
  ControllerIdentity identity;
  identity.protocolVersion = bytes[0];
  if (identity.protocolVersion != kVersion)
    return fail(ErrorCode::Unsupported, "the controller speaks protocol version " +
                                            std::to_string(identity.protocolVersion) + "; this driver knows version " +
                                            std::to_string(kVersion));
  identity.firmwareMajor = bytes[1];
  identity.firmwareMinor = bytes[2];
  identity.capabilities = le32(bytes, 4);
  identity.patternCount = le16(bytes, 8);
  identity.projectorWidth = le16(bytes, 10);
  identity.projectorHeight = le16(bytes, 12);
  const auto serial = bytes.subspan(16, 16);
  for (const std::uint8_t c : serial) {
    if (c == 0) break;
    identity.serial.push_back(static_cast<char>(c));
  }
  return identity;
}

Result<ControllerStatus> decodeStatusReport(std::span<const std::uint8_t> bytes) {
  if (bytes.size() != kStatusReportSize)
    return fail(ErrorCode::Corrupt, "a status report of " + std::to_string(bytes.size()) + " bytes; it is " +
                                        std::to_string(kStatusReportSize));
  if (bytes[0] != kStatusReportId)
    return fail(ErrorCode::Corrupt, "a status report with report id " + hexByte(bytes[0]) + "; it is " +
                                        hexByte(kStatusReportId) + " ('S')");
  ControllerStatus status;
  status.sequence = bytes[1];
  status.temperatureC = static_cast<std::int16_t>(le16(bytes, 2)) / 100.0;
  status.faults = le16(bytes, 4);
  status.pattern = le16(bytes, 6);
  status.intensityPerMille = le16(bytes, 8);
  status.triggerEdges = le32(bytes, 10);
  return status;
}

}  // namespace scanstation::head_protocol
