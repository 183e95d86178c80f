scanstation_module(NAME rig
  SOURCES src/camera_model.cpp src/patterns.cpp src/rig_definition.cpp src/validate.cpp
          src/rig_toml.cpp src/rig_json.cpp
  PUBLIC_DEPS scanstation::common
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
