# The head controllers through the real libusb code path, against umockdev: an emulated
# controller (reusable: the hardware rig's end-to-end test adds a dozen of them) and golden
# traces of the protocol, replayed strictly by umockdev's pcap replay.
if(UMOCKDEV_FOUND)
  add_library(scanstation_emulated_head_controller STATIC emulated_head_controller.cpp)
  target_include_directories(scanstation_emulated_head_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(scanstation_emulated_head_controller PUBLIC PkgConfig::UMOCKDEV scanstation::common
    PRIVATE scanstation_warnings)
endif()
scanstation_umockdev_test(NAME usb_emulated_test
  SOURCES usb_emulated_test.cpp golden_trace_test.cpp usbmon_trace.cpp
  DEPS scanstation::usb scanstation_emulated_head_controller)
