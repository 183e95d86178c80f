# The hardware rig end to end, through the real V4L2, libusb and libgpiod code paths against a
# whole booth that umockdev emulates (12 cameras, 12 head controllers, the GPIO board), serving
# the frames of the daemon tests' synthesised recording.
scanstation_umockdev_test(NAME hardware_rig_emulated_test SOURCES emulated_booth.cpp hardware_rig_emulated_test.cpp
  DEPS scanstation::hardware scanstation::pipeline scanstation::body scanstation_test_support
    scanstation_emulated_camera scanstation_emulated_head_controller scanstation_emulated_gpiochip
  SERIAL)
if(TARGET hardware_rig_emulated_test)
  # Built by tests/integration/daemon (daemon_test_recording).
  target_compile_definitions(hardware_rig_emulated_test PRIVATE
    SCANSTATION_DAEMON_RECORDING="${CMAKE_BINARY_DIR}/tests/integration/daemon/recording")
  add_dependencies(hardware_rig_emulated_test daemon_test_recording)
endif()
