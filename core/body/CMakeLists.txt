find_package(fmt REQUIRED)  # messages that name values; spdlog depends on it already
scanstation_module(NAME body
  SOURCES src/section.cpp src/zero_contours.cpp src/surface_sections.cpp src/cloud_sections.cpp src/mesh_sections.cpp
    src/slice_stack.cpp src/stack_repair.cpp src/segmentation.cpp src/measurements.cpp
    src/level_of_detail.cpp src/ring_weave.cpp src/body_surface.cpp src/semantic_body.cpp src/body_files.cpp src/level_of_detail_toml.cpp
  PUBLIC_DEPS scanstation::mesh
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
