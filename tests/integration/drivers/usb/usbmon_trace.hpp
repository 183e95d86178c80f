#pragma once
// A readable text trace of USB transfers (traces/*.trace) and its conversion to a usbmon
// capture (pcap, DLT_USB_LINUX_MMAPPED 220) that umockdev replays strictly: every URB the host
// submits must match the next recorded one (type, endpoint, setup, length, OUT bytes) or it is
// never completed and the host times out.
//
// One transfer per line ('#' starts a comment):
//   control <bmRequestType> <bRequest> <wValue> <wIndex> <wLength> -> <IN bytes...> | ok | stall
//   interrupt-in <endpoint> <length> submitted
//   interrupt-in <endpoint> -> <bytes...>
// Every number is hex; wValue, wIndex and wLength as the 16-bit values of the setup stage.

#include <cstdint>
#include <string>
#include <vector>

#include "scanstation/common/error.hpp"

namespace scanstation::emulated {

// The capture of `traceText` for the device at `busNumber`/`deviceNumber`, as bytes.
// InvalidInput naming the line that does not parse.
Result<std::vector<std::uint8_t>> usbmonCaptureFromTrace(const std::string& traceText, int busNumber,
                                                          int deviceNumber);

}  // namespace scanstation::emulated
