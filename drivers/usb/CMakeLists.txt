# The head controllers over libusb-1.0 (docs/head-controller-protocol.md): the protocol logic
# above a transport seam, the libusb transport and the bus with its hotplug thread.
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_package(Threads REQUIRED)
scanstation_module(NAME usb
  SOURCES src/head_controller_protocol.cpp src/usb_head_controller.cpp src/libusb_transport.cpp
          src/usb_head_controller_bus.cpp
  PUBLIC_DEPS scanstation::drivers
  PRIVATE_DEPS PkgConfig::LIBUSB spdlog::spdlog Threads::Threads)
