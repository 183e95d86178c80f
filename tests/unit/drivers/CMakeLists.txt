# The rig's state machine is tested once, against the simulated rig (STYLE.md, "What to take" 1).
scanstation_test(NAME drivers_test SOURCES rig_state_machine_test.cpp recording_rig_test.cpp
  DEPS scanstation::drivers scanstation::recording_rig scanstation::replay scanstation_test_support)

# Each backend's logic behind its seam, against in-memory fakes.
add_subdirectory(v4l2)
add_subdirectory(usb)
add_subdirectory(gpio)
add_subdirectory(hardware)
