# filled by the hardware driver
