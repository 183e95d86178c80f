# filled by the usb driver
