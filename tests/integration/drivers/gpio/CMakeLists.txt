# The libgpiod backend against an emulated gpiochip (umockdev, in-process).
if(UMOCKDEV_FOUND)
  # The emulated chip, for any test that needs the station's GPIO board (emulated_gpiochip.hpp).
  add_library(scanstation_emulated_gpiochip STATIC emulated_gpiochip.cpp)
  target_include_directories(scanstation_emulated_gpiochip PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(scanstation_emulated_gpiochip PUBLIC scanstation::common PkgConfig::UMOCKDEV
    PRIVATE scanstation_warnings)
endif()
scanstation_umockdev_test(NAME gpio_emulated_test SOURCES gpio_emulated_test.cpp
  DEPS scanstation::gpio scanstation_emulated_gpiochip)
