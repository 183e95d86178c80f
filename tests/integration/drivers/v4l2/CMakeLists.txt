# v4l2 tests against emulated devices
