scanstation_test(NAME rig_test
  SOURCES patterns_test.cpp camera_model_test.cpp rig_toml_test.cpp rig_json_test.cpp validate_test.cpp
  DEPS scanstation::rig)
