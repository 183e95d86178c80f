# gpio tests against emulated devices
