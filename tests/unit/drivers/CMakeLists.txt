# The rig's state machine is tested once, against the simulated rig (STYLE.md, "What to take" 1).
scanstation_test(NAME drivers_test SOURCES rig_state_machine_test.cpp
  DEPS scanstation::drivers scanstation::replay scanstation_test_support)
