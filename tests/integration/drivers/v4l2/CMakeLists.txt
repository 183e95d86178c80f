# The V4L2 camera through the real system calls, against cameras umockdev emulates.
# The emulated camera, for this test and for the hardware rig's end-to-end test.
scanstation_emulated_device(NAME scanstation_emulated_camera SOURCES emulated_camera.cpp)
scanstation_umockdev_test(NAME v4l2_emulated_test SOURCES v4l2_emulated_test.cpp
  DEPS scanstation::v4l2 scanstation_emulated_camera)
