# v4l2 tests
