# The head controllers through the real libusb code path, against umockdev: an emulated
# controller (reusable: the hardware rig's end-to-end test adds a dozen of them) and golden
# traces of the protocol, replayed strictly by umockdev's pcap replay.
scanstation_emulated_device(NAME scanstation_emulated_head_controller SOURCES emulated_head_controller.cpp)
scanstation_umockdev_test(NAME usb_emulated_test
  SOURCES usb_emulated_test.cpp golden_trace_test.cpp usbmon_trace.cpp
  DEPS scanstation::usb scanstation_emulated_head_controller)
