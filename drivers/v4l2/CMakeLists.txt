# filled by the v4l2 driver
