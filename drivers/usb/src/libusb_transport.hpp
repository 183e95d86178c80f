#pragma once
// The UsbTransport over one open libusb device handle (internal to the usb module).

#include "scanstation/drivers/usb/usb_transport.hpp"

struct libusb_device_handle;

namespace scanstation {

class LibusbTransport final : public UsbTransport {
 public:
  // Does not own `handle`: the bus closes it, after the controller has let go of this transport.
  explicit LibusbTransport(libusb_device_handle* handle) : handle_(handle) {}
  TransferResult<std::vector<std::uint8_t>> controlIn(const ControlSetup& setup,
                                                      std::chrono::milliseconds timeout) override;
  TransferResult<void> controlOut(const ControlSetup& setup, std::chrono::milliseconds timeout) override;

 private:
  libusb_device_handle* handle_;
};

// libusb's words for an error code: "LIBUSB_ERROR_BUSY (Resource busy)".
std::string libusbErrorText(int code);

}  // namespace scanstation
