scanstation_module(NAME fusion
  SOURCES src/floor.cpp src/clean_head.cpp src/voxel_fusion.cpp src/scan_processor.cpp src/scan_report.cpp
  PUBLIC_DEPS scanstation::scan scanstation::mesh)
