# The hardware rig's logic (schedule, safety, hotplug, self test) against an in-memory booth on a
# fake clock, and the station wiring's loader.
scanstation_test(NAME hardware_rig_test SOURCES fake_booth.cpp hardware_rig_test.cpp station_wiring_test.cpp
  DEPS scanstation::hardware scanstation::recording_rig scanstation_test_support)
