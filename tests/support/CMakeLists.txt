# Helpers shared by tests and benchmarks: reference algorithms and seeded random maps.
add_library(quadtrack_test_support reference_dijkstra.cpp random_maps.cpp)
target_include_directories(quadtrack_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(quadtrack_test_support PUBLIC quadtrack::map PRIVATE quadtrack_build_flags)
