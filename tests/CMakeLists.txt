# Which suites this tree builds: all of them unless QUADTRACK_TEST_SUITES names some (the
# ThreadSanitizer tree builds only the suites that start threads).
set(QUADTRACK_TEST_SUITES "" CACHE STRING "Test suites to build (empty: all)")

# Tests this tree leaves out (full gtest names, * and ? allowed): the sanitizer trees leave
# out what their phase of `make test` need not repeat (the Makefile says which and why).
set(QUADTRACK_TEST_EXCLUDE "" CACHE STRING "Tests this tree does not run (gtest names)")

# quadtrack_add_test(NAME SOURCES... DEPS... [SLOW TEST...] [SERIAL TEST...] [HEAVY SUITE...]
# [SPLIT SUITE...] [WAITING SUITE...]): one gtest executable per module suite, and a ctest
# test per gtest test suite in it (cmake/QuadtrackSuiteDiscovery.cmake, after each link). The
# SLOW tests (over 20 s in Release) have their own ctest tests labelled `slow`, which `make
# check` leaves out; the SERIAL ones have their own, run alone (ctest's RUN_SERIAL). HEAVY
# suites (10 s or more in some tree) start first; a SPLIT suite's tests each have their own
# ctest test; WAITING suites (real-time waits, a tenth of a core or less) hold no core slot,
# so that `make test` runs them beside the computing ones. CTEST_PROPERTIES entries ("TEST
# PROPERTY VALUE ...") set more properties of a generated ctest test (fixtures, environment).
# Everything the suites run, for `make test` (which builds no benchmark programs): each
# suite joins it, with the command-line program that the CLI and campaign suites run.
add_custom_target(quadtrack_tests)
add_dependencies(quadtrack_tests quadtrack)

# quadtrack_add_suite_ctests(NAME SLOW SERIAL): the ctest tests of suite executable NAME,
# listed from its --gtest_list_tests whenever it, the lists or the script change; ctest reads
# them if the suite was built, and reports the suite as not built otherwise. (Serial tests
# measure real-time throughput: with another suite's computation on the second core, what
# they measure would be the neighbour.)
function(quadtrack_add_suite_ctests name slow serial heavy split waiting properties)
  set(lists_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_suite_lists.cmake")
  set(ctest_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_suites.cmake")
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_include.cmake")
  file(CONFIGURE OUTPUT "${lists_file}" CONTENT
       "set(SLOW [=[${slow}]=])\nset(SERIAL [=[${serial}]=])\nset(EXCLUDE [=[${QUADTRACK_TEST_EXCLUDE}]=])\nset(HEAVY [=[${heavy}]=])\nset(SPLIT [=[${split}]=])\nset(WAITING [=[${waiting}]=])\n")
  set(script "${PROJECT_SOURCE_DIR}/cmake/QuadtrackSuiteDiscovery.cmake")
  add_custom_command(OUTPUT "${ctest_file}"
    COMMAND ${CMAKE_COMMAND} -D "TEST_EXECUTABLE=$<TARGET_FILE:${name}>" -D "CTEST_FILE=${ctest_file}"
            -D "LISTS_FILE=${lists_file}" -D "WORKING_DIRECTORY=${CMAKE_CURRENT_BINARY_DIR}" -P "${script}"
    DEPENDS ${name} "${lists_file}" "${script}"
    COMMENT "Listing the ctest tests of ${name}"
    VERBATIM)
  add_custom_target(${name}_ctests ALL DEPENDS "${ctest_file}")
  add_dependencies(quadtrack_tests ${name}_ctests)
  set(extra "")
  foreach(entry IN LISTS properties)  # "CTEST_TEST PROPERTY VALUE ...", after the listing's own
    string(REGEX REPLACE "^([^ ]+) (.*)$" "\\1" test_name "${entry}")
    string(REGEX REPLACE "^([^ ]+) (.*)$" "\\2" test_properties "${entry}")
    string(APPEND extra "  set_tests_properties([=[${test_name}]=] PROPERTIES ${test_properties})\n")
  endforeach()
  file(WRITE "${include_file}"
       "if(EXISTS [=[${ctest_file}]=])\n  include([=[${ctest_file}]=])\n${extra}else()\n"
       "  add_test([=[${name}_NOT_BUILT]=] [=[${name}_NOT_BUILT]=])\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include_file}")
endfunction()

function(quadtrack_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;SLOW;SERIAL;HEAVY;SPLIT;WAITING;CTEST_PROPERTIES" ${ARGN})
  if(QUADTRACK_TEST_SUITES AND NOT name IN_LIST QUADTRACK_TEST_SUITES)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  add_dependencies(quadtrack_tests ${name})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} quadtrack_test_support quadtrack_test_harness GTest::gtest
                                        GTest::gtest_main quadtrack_build_flags)
  target_compile_options(${name} PRIVATE ${QUADTRACK_TEST_OPTIMIZATION})
  target_compile_definitions(${name} PRIVATE
    QUADTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    QUADTRACK_CLI="$<TARGET_FILE:quadtrack>")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  quadtrack_precompile(${name} TEST quadtrack_test_harness)
  quadtrack_unity(${name})
  quadtrack_add_suite_ctests(${name} "${ARG_SLOW}" "${ARG_SERIAL}" "${ARG_HEAVY}" "${ARG_SPLIT}" "${ARG_WAITING}"
                             "${ARG_CTEST_PROPERTIES}")
endfunction()

quadtrack_add_test(common_tests SOURCES common/test_yaml_reader.cpp common/test_line_file.cpp common/test_axis_box.cpp common/test_angles.cpp common/test_pinhole_camera.cpp common/test_rotation.cpp common/test_serial_worker.cpp common/test_decimating_series.cpp DEPS quadtrack::common opencv_core opencv_calib3d)
quadtrack_add_test(scenario_tests SOURCES scenario/test_scenario.cpp DEPS quadtrack::scenario)
quadtrack_add_test(map_tests SOURCES map/test_voxel_grid.cpp map/test_pcd_io.cpp DEPS quadtrack::map)
quadtrack_add_test(planning_tests SOURCES planning/test_astar.cpp planning/test_corridor.cpp planning/test_monotone_queue.cpp
  planning/test_jump_point_rules.cpp planning/test_bernstein.cpp planning/test_power_basis.cpp planning/test_qp_solver.cpp planning/test_qp_json.cpp planning/test_kkt_systems.cpp planning/test_farkas_refit.cpp planning/test_bezier_qp.cpp planning/test_time_allocation.cpp planning/test_boundary_split.cpp planning/test_reference_fit.cpp planning/test_tracking_planner.cpp planning/test_trajectory_metrics.cpp planning/test_visible_goal.cpp
  DEPS quadtrack::planning quadtrack::scenario quadtrack::cli)
quadtrack_add_test(target_tests SOURCES target/test_ctrv_model.cpp target/test_target_ekf.cpp target/test_target_predictor.cpp
  target/test_tag_detector.cpp target/test_tag_pose.cpp target/test_tag_measurement.cpp
  DEPS quadtrack::target quadtrack::scenario quadtrack_tag_image opencv_imgcodecs)
quadtrack_add_test(sim_tests SOURCES sim/test_dynamics.cpp sim/test_imu.cpp sim/test_renderer.cpp
  DEPS quadtrack::sim quadtrack::target opencv_core
  SPLIT Renderer)
quadtrack_add_test(worldgen_tests SOURCES worldgen/test_floor_map.cpp worldgen/test_world_generator.cpp
  DEPS quadtrack::worldgen quadtrack::map)
quadtrack_add_test(mavlink_tests SOURCES mavlink/test_codec.cpp mavlink/test_frame_parser.cpp mavlink/test_ned_enu.cpp mavlink/test_node_interop.cpp mavlink/test_offboard_state_machine.cpp mavlink/test_link.cpp mavlink/test_offboard_companion.cpp
  DEPS quadtrack::mavlink WAITING OffboardCompanion)
quadtrack_add_test(mcap_tests SOURCES mcap/test_mcap.cpp mcap/test_mcap_interop.cpp DEPS quadtrack::mcap nlohmann_json::nlohmann_json)
# run.mcap of the closed loop and of `quadtrack run`, read by @mcap/core.
quadtrack_add_test(run_mcap_tests SOURCES mcap/test_run_mcap.cpp DEPS quadtrack::system quadtrack::mcap HEAVY RunMcap)
if(TARGET run_mcap_tests)
  add_dependencies(run_mcap_tests quadtrack)
endif()
quadtrack_add_test(ros_tests SOURCES ros/test_bag_dataset.cpp ros/test_bag_cli.cpp DEPS quadtrack::ros nlohmann_json::nlohmann_json
  HEAVY BagCli ImageKinds/BagOfV101 BagDataset)
if(TARGET ros_tests)
  add_dependencies(ros_tests quadtrack)  # its command-line tests run the real binary
endif()
# The ROS 1 node's layer (src/ros/node_io) against a real master (rosmaster, rosbag play and
# record, python3-rosbag).
quadtrack_add_test(ros_node_tests SOURCES ros/test_node_io.cpp
  DEPS quadtrack_node_io quadtrack_rosbag_io nlohmann_json::nlohmann_json WAITING RosNode)
# quadtrack_node on a played run's bag and on `run --ros`: the node, the CLI that makes the
# bag or publishes, a real master, at real time. Release only: its parts have their suites
# under the sanitizers (NodeIo in ros_node_tests, TrackingCore in system_tests), and the whole
# at a sanitizer's tenth of the speed would cost `make test` minutes.
if(QUADTRACK_SANITIZE STREQUAL "OFF")
  # The serial played-bag test plays a run that QuadtrackNodePlayedRun makes first, beside
  # the other tests (ctest's fixture: the 10 s it takes are not spent with a core idle).
  set(_played_run "QUADTRACK_PLAYED_RUN=${CMAKE_CURRENT_BINARY_DIR}/played_run")
  quadtrack_add_test(quadtrack_node_tests SOURCES ros/test_quadtrack_node.cpp DEPS quadtrack::ros quadtrack::mavlink nlohmann_json::nlohmann_json
    SERIAL QuadtrackNode.TracksAPlayedRunAsTheOfflineVioDoes HEAVY QuadtrackNode QuadtrackNodePlayedRun
    CTEST_PROPERTIES "QuadtrackNodePlayedRun FIXTURES_SETUP played_run ENVIRONMENT [=[${_played_run}]=]"
                     "QuadtrackNode.TracksAPlayedRunAsTheOfflineVioDoes FIXTURES_REQUIRED played_run ENVIRONMENT [=[${_played_run}]=]")
endif()
if(TARGET quadtrack_node_tests)
  add_dependencies(quadtrack_node_tests quadtrack quadtrack_node)
  target_compile_definitions(quadtrack_node_tests PRIVATE QUADTRACK_NODE="$<TARGET_FILE:quadtrack_node>")
endif()
# The replay page: its text and server in every tree; in Release, the page in Debian's
# Chromium (playwright-core from src/viewer/web's npm packages), exported and served.
quadtrack_add_test(viewer_tests SOURCES viewer/test_view.cpp DEPS quadtrack::viewer nlohmann_json::nlohmann_json
  HEAVY ViewInChromium WAITING PageServer)
if(TARGET viewer_tests)
  add_dependencies(viewer_tests quadtrack)
  target_compile_definitions(viewer_tests PRIVATE
    QUADTRACK_VIEWER_NODE_MODULES="${PROJECT_SOURCE_DIR}/src/viewer/web/node_modules")
  if(QUADTRACK_SANITIZE STREQUAL "OFF")
    target_compile_definitions(viewer_tests PRIVATE QUADTRACK_BROWSER_TESTS)
  endif()
endif()
quadtrack_add_test(campaign_tests SOURCES campaign/test_campaign.cpp DEPS quadtrack::campaign)
if(TARGET campaign_tests)
  add_dependencies(campaign_tests quadtrack)  # its end-to-end test runs the real binary
endif()
quadtrack_add_test(control_tests SOURCES control/test_geometric_controller.cpp control/test_yaw_controller.cpp DEPS quadtrack::control quadtrack::sim)
quadtrack_add_test(plot_tests SOURCES plot/test_axis_ticks.cpp plot/test_svg_document.cpp plot/test_line_plot.cpp plot/test_scene_plot.cpp DEPS quadtrack::plot)
quadtrack_add_test(system_tests SOURCES system/test_tracking_loop.cpp system/test_tracking_horizon.cpp system/test_pursuit_state_machine.cpp system/test_search_sweep.cpp system/test_planning_map.cpp system/test_odometry.cpp system/test_loop_options.cpp system/test_vio_in_loop.cpp system/test_rig_cameras.cpp system/test_simulated_vehicle.cpp system/test_fisheye_vio.cpp system/test_camera_image_recorder.cpp system/test_fault_injector.cpp system/test_faults_in_the_loop.cpp DEPS quadtrack::system
  SLOW TrackingLoop.ObstaclesGoesAroundTheWallAndRegainsTheTarget VioInTheLoop.FliesTheOpenRoomOnItsOwnEstimate
  HEAVY TrackingLoop VioInTheLoop FisheyeVio)
quadtrack_add_test(vio_tests
  SOURCES
    vio/test_euroc_dataset.cpp
    vio/test_kalibr_calibration.cpp
    vio/test_trajectory_evaluation.cpp
    vio/test_feature_tracker.cpp
    vio/test_imu_preintegration.cpp
    vio/test_imu_factor.cpp
    vio/test_marginalization.cpp
    vio/test_reprojection_factor.cpp
    vio/test_stereo_inertial_odometry.cpp
    vio/test_stereo_inertial_initializer.cpp
    vio/test_imu_propagator.cpp
    vio/test_imu_spike_filter.cpp
  DEPS quadtrack::vio GTest::gmock)
quadtrack_add_test(apps_tests SOURCES apps/test_cli.cpp apps/test_sweep_weights.cpp apps/test_sitl.cpp DEPS quadtrack::cli quadtrack_tag_image
  SLOW CliTest.VioFollowsARenderedFlightWithinHalfAPercentOfItsLength
  HEAVY CliTest Fly WAITING Fly Sitl)
if(TARGET apps_tests)
  add_dependencies(apps_tests quadtrack)
endif()
# Our QP solver against Ipopt on random corridor QPs: its own executable, as the only
# suite that links Ipopt (a test-only dependency). The sanitizer trees leave it out: it
# checks numbers against a reference, which the Release tree does, not memory.
if(QUADTRACK_BUILD_ORACLE)
  quadtrack_add_test(qp_oracle_tests SOURCES planning/test_qp_oracle.cpp DEPS quadtrack::planning quadtrack_ipopt_support
    SLOW QpOracle.*)
endif()
