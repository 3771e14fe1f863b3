# The commands as a library, so that tests and benchmarks can call them without a process.
quadtrack_add_library(cli
  SOURCES quadtrack_command.cpp cli_parsing.cpp dataset_input.cpp convert_command.cpp campaign_command.cpp corridor_command.cpp detect_command.cpp eval_command.cpp generate_command.cpp plan_command.cpp render_command.cpp run_command.cpp sitl_command.cpp fly_command.cpp link_options.cpp mavlink_vehicle.cpp stop_on_signal.cpp sweep_weights_command.cpp vio_command.cpp view_command.cpp
  DEPS quadtrack::viewer quadtrack::ros quadtrack::mavlink quadtrack::campaign quadtrack::worldgen quadtrack::system quadtrack::planning quadtrack::target quadtrack::sim quadtrack::vio quadtrack::scenario opencv_imgcodecs CLI11::CLI11 nlohmann_json::nlohmann_json)

# One translation unit for all the commands: each of them instantiates CLI11's and
# nlohmann-json's inline code, which compiled 9 times took 120 s of CPU, once 17 s.
set_target_properties(quadtrack_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)

add_executable(quadtrack main.cpp)
target_link_libraries(quadtrack PRIVATE quadtrack::cli quadtrack_build_flags)
