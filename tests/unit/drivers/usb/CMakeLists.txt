# usb tests
