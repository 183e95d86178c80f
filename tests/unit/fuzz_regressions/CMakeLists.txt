# The fuzzers' seeds and every input that once crashed one, replayed through the same feed
# functions (fuzz/targets.cpp) by the normal build, so also under ASan+UBSan in its sanitizer pass.
include(${PROJECT_SOURCE_DIR}/fuzz/targets.cmake)
scanstation_test(NAME fuzz_regressions_test SOURCES fuzz_regressions_test.cpp DEPS scanstation_fuzz_targets scanstation::common)
