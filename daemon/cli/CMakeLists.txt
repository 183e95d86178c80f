# The command-line tool: every pipeline stage runnable alone on files.
# CLI11 is costly to compile, so only main.cpp sees it; each command is its own file.
add_executable(scanstation main.cpp synth_command.cpp capture_command.cpp hardware_commands.cpp inspect_command.cpp process_command.cpp body_command.cpp garment_commands.cpp report_error.cpp)
target_link_libraries(scanstation PRIVATE scanstation::synth scanstation::pipeline scanstation::hardware scanstation::body scanstation::garment scanstation::dressing CLI11::CLI11 spdlog::spdlog
  scanstation_warnings)
