# quadtrack_add_bench(NAME SOURCES... DEPS...): one Google Benchmark program per area.
function(quadtrack_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark quadtrack_build_flags)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

quadtrack_add_bench(bench_corridor SOURCES bench_corridor.cpp DEPS quadtrack::cli quadtrack_test_support)
quadtrack_add_bench(bench_planner SOURCES bench_planner.cpp DEPS quadtrack::cli)
quadtrack_add_bench(bench_qp SOURCES bench_qp.cpp DEPS quadtrack::cli quadtrack_test_support quadtrack_ipopt_support)
quadtrack_add_bench(bench_tag_detection SOURCES bench_tag_detection.cpp
  DEPS quadtrack::target quadtrack_tag_image opencv_imgcodecs opencv_imgproc)
target_compile_definitions(bench_tag_detection PRIVATE QUADTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
quadtrack_add_bench(bench_target_ekf SOURCES bench_target_ekf.cpp DEPS quadtrack::target)
quadtrack_add_bench(bench_render SOURCES bench_render.cpp DEPS quadtrack::sim)
quadtrack_add_bench(bench_sim_dynamics SOURCES bench_sim_dynamics.cpp DEPS quadtrack::sim)
quadtrack_add_bench(bench_sensor_simulation SOURCES bench_sensor_simulation.cpp DEPS quadtrack::cli)
