# The V4L2 camera through the real system calls, against cameras umockdev emulates.
if(UMOCKDEV_FOUND)
  # The emulated camera, for this test and for the hardware rig's end-to-end test.
  add_library(scanstation_emulated_camera STATIC emulated_camera.cpp)
  target_include_directories(scanstation_emulated_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(scanstation_emulated_camera PUBLIC scanstation::common PkgConfig::UMOCKDEV
    PRIVATE scanstation_warnings)
endif()
scanstation_umockdev_test(NAME v4l2_emulated_test SOURCES v4l2_emulated_test.cpp
  DEPS scanstation::v4l2 scanstation_emulated_camera)
