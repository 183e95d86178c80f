#pragma once
// The seam under the head controller's protocol: one control transfer at a time, as libusb
// does it. The libusb transport (src/libusb_transport.cpp) implements it for the station; the
// protocol's unit tests implement it in memory.

#include <chrono>
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

namespace scanstation {

// The setup stage of a control transfer (USB 2.0, 9.3).
struct ControlSetup {
  std::uint8_t requestType = 0;  // bmRequestType: 0x80 set for IN
  std::uint8_t request = 0;      // bRequest
  std::uint16_t value = 0;       // wValue
  std::uint16_t index = 0;       // wIndex
  std::uint16_t length = 0;      // wLength: bytes expected back (IN); 0 for the protocol's OUT requests
  bool operator==(const ControlSetup&) const = default;
  bool isIn() const { return (requestType & 0x80) != 0; }
};

// How a transfer failed; the protocol layer turns each kind into its own ErrorCode.
struct TransferFailure {
  enum class Kind {
    Timeout,   // no answer within the timeout (LIBUSB_ERROR_TIMEOUT)
    Stall,     // the device refused the request (LIBUSB_ERROR_PIPE)
    NoDevice,  // the device is gone (LIBUSB_ERROR_NO_DEVICE)
    Other,     // anything else the OS or libusb said
  };
  Kind kind = Kind::Other;
  std::string detail;  // what libusb said, for the message
};

template <typename T>
using TransferResult = std::expected<T, TransferFailure>;

class UsbTransport {
 public:
  virtual ~UsbTransport() = default;
  // An IN request; returns the bytes the device sent (at most setup.length, maybe fewer).
  virtual TransferResult<std::vector<std::uint8_t>> controlIn(const ControlSetup& setup,
                                                              std::chrono::milliseconds timeout) = 0;
  // An OUT request without a data stage (every OUT request of the protocol carries its
  // values in wValue and wIndex).
  virtual TransferResult<void> controlOut(const ControlSetup& setup, std::chrono::milliseconds timeout) = 0;
};

}  // namespace scanstation
