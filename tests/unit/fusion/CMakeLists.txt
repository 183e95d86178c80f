scanstation_test(NAME fusion_test SOURCES cloud_accuracy_test.cpp voxel_fusion_test.cpp
  DEPS scanstation_scan_fixtures scanstation::io)
