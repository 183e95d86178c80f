scanstation_test(NAME rig_test SOURCES patterns_test.cpp DEPS scanstation::rig)
