# The station-lines logic behind its seam, against an in-memory chip and a FakeClock.
scanstation_test(NAME gpio_test SOURCES station_lines_test.cpp DEPS scanstation::gpio)
