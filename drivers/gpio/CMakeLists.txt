# filled by the gpio driver
