# The commands as a library, so that tests and benchmarks can call them without a process.
quadtrack_add_library(cli
  SOURCES cli_parsing.cpp corridor_command.cpp detect_command.cpp eval_command.cpp plan_command.cpp render_command.cpp run_command.cpp sweep_weights_command.cpp vio_command.cpp
  DEPS quadtrack::system quadtrack::planning quadtrack::target quadtrack::sim quadtrack::vio quadtrack::scenario opencv_imgcodecs CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(quadtrack main.cpp)
target_link_libraries(quadtrack PRIVATE quadtrack::cli quadtrack_build_flags)
