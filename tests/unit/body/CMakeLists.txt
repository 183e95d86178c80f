scanstation_test(NAME body_test
  SOURCES section_test.cpp surface_sections_test.cpp level_of_detail_test.cpp body_pipeline_test.cpp stack_repair_test.cpp ring_weave_test.cpp
  DEPS scanstation::body scanstation::io scanstation::mesh scanstation_scan_fixtures nlohmann_json::nlohmann_json)
