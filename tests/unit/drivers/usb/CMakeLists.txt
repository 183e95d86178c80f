# The head controller's protocol logic against an in-memory transport.
scanstation_test(NAME usb_test SOURCES usb_head_controller_test.cpp DEPS scanstation::usb)
