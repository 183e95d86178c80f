# The libgpiod backend against an emulated gpiochip (umockdev, in-process).
# The emulated chip, for any test that needs the station's GPIO board (emulated_gpiochip.hpp).
scanstation_emulated_device(NAME scanstation_emulated_gpiochip SOURCES emulated_gpiochip.cpp)
scanstation_umockdev_test(NAME gpio_emulated_test SOURCES gpio_emulated_test.cpp
  DEPS scanstation::gpio scanstation_emulated_gpiochip)
