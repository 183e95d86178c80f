# hardware tests against emulated devices
