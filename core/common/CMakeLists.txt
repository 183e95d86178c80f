scanstation_module(NAME common
  SOURCES src/error.cpp src/clock.cpp src/files.cpp src/json_fields.cpp src/logging.cpp src/parallel.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS spdlog::spdlog)
