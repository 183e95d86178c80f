scanstation_test(NAME synth_test SOURCES cylinder_test.cpp synthesiser_test.cpp DEPS scanstation::synth)
