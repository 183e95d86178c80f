# The station's GPIO lines (trigger, interlock, e-stop, strobes, lamps) on libgpiod 1.6.
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
scanstation_module(NAME gpio
  SOURCES src/station_lines.cpp src/gpiod_chip.cpp
  PUBLIC_DEPS scanstation::drivers
  PRIVATE_DEPS PkgConfig::GPIOD fmt::fmt)
