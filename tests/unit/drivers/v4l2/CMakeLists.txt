# The V4L2 camera's logic behind its syscall seam, against an in-memory device.
scanstation_test(NAME v4l2_test SOURCES v4l2_camera_test.cpp fake_v4l2.cpp DEPS scanstation::v4l2)
