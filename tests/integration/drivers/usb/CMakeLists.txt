# usb tests against emulated devices
