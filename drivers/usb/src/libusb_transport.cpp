#include "libusb_transport.hpp"

#include <libusb.h>

namespace scanstation {
namespace {

TransferFailure failure(int code) {
  switch (code) {
    case LIBUSB_ERROR_TIMEOUT: return {TransferFailure::Kind::Timeout, libusbErrorText(code)};
    case LIBUSB_ERROR_PIPE: return {TransferFailure::Kind::Stall, libusbErrorText(code)};
    case LIBUSB_ERROR_NO_DEVICE: return {TransferFailure::Kind::NoDevice, libusbErrorText(code)};
    default: return {TransferFailure::Kind::Other, libusbErrorText(code)};
  }
}

// The one place a control transfer reaches libusb.
int controlTransfer(libusb_device_handle* handle, const ControlSetup& setup, std::uint8_t* data,
                    std::chrono::milliseconds timeout) {
  return libusb_control_transfer(handle, setup.requestType, setup.request, setup.value, setup.index, data,
                                 setup.length, static_cast<unsigned>(timeout.count()));
}

}  // namespace

std::string libusbErrorText(int code) {
  return std::string(libusb_error_name(code)) + " (" + libusb_strerror(code) + ")";
}

TransferResult<std::vector<std::uint8_t>> LibusbTransport::controlIn(const ControlSetup& setup,
                                                                     std::chrono::milliseconds timeout) {
  std::vector<std::uint8_t> data(setup.length);
  const int received = controlTransfer(handle_, setup, data.data(), timeout);
  if (received < 0) return std::unexpected(failure(received));
  data.resize(static_cast<std::size_t>(received));
  return data;
}

TransferResult<void> LibusbTransport::controlOut(const ControlSetup& setup, std::chrono::milliseconds timeout) {
  const int sent = controlTransfer(handle_, setup, nullptr, timeout);
  if (sent < 0) return std::unexpected(failure(sent));
  return {};
}

}  // namespace scanstation
