# Helpers shared by tests and benchmarks: reference algorithms and seeded random maps.
add_library(quadtrack_test_support reference_dijkstra.cpp random_maps.cpp)
target_include_directories(quadtrack_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(quadtrack_test_support PUBLIC quadtrack::map PRIVATE quadtrack_build_flags)
quadtrack_precompile(quadtrack_test_support CORE quadtrack_common)

if(QUADTRACK_BUILD_TESTS)
  # What only the gtest suites use (running commands), compiled as they are: it owns their
  # precompiled headers (GoogleTest on top of the core set), which need the suites' flags.
  add_library(quadtrack_test_harness command_output.cpp)
  target_include_directories(quadtrack_test_harness PUBLIC ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(quadtrack_test_harness PRIVATE quadtrack::common GTest::gtest quadtrack_build_flags)
  target_compile_options(quadtrack_test_harness PRIVATE ${QUADTRACK_TEST_OPTIMIZATION})
  quadtrack_precompile(quadtrack_test_harness TEST quadtrack_test_harness)
endif()

if(QUADTRACK_BUILD_ORACLE OR QUADTRACK_BUILD_BENCH)
  # Ipopt (Debian's coinor-libipopt-dev, with MUMPS) as a reference QP solver: a library of
  # its own so that only the oracle test and the QP benchmark link it, and never src/.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
  add_library(quadtrack_ipopt_support ipopt_qp.cpp)
  target_include_directories(quadtrack_ipopt_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(quadtrack_ipopt_support PUBLIC quadtrack::planning PRIVATE PkgConfig::IPOPT fmt::fmt
                                                quadtrack_build_flags)
  quadtrack_precompile(quadtrack_ipopt_support CORE quadtrack_common)
endif()

# Rendered AprilTag images with known poses, for the target and CLI tests and the benchmarks.
add_library(quadtrack_tag_image tag_image.cpp)
target_include_directories(quadtrack_tag_image PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(quadtrack_tag_image PUBLIC quadtrack::common opencv_core PRIVATE apriltag::apriltag
                                          quadtrack_build_flags)
quadtrack_precompile(quadtrack_tag_image CORE quadtrack_common)
