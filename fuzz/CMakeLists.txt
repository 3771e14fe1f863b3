# libFuzzer harnesses (issue 23): one executable per parser of input a user or a wire hands
# us, fuzz_NAME from fuzz_NAME.cpp, with its seeds in corpus/NAME/. Added only when
# QUADTRACK_FUZZ is ON (clang): then every library of the tree compiles with
# -fsanitize=fuzzer-no-link,address,undefined (cmake/QuadtrackWarnings.cmake) and each
# harness links libFuzzer's main with -fsanitize=fuzzer,address,undefined. `fuzzers` builds
# them all and only the libraries they need; scripts/fuzz.sh (make fuzz, make fuzz-smoke)
# builds the tree build-fuzz and runs them.

if(QUADTRACK_FUZZ)
  add_custom_target(fuzzers)
else()
  add_library(quadtrack_fuzz_replay_main OBJECT replay_main.cpp)
  target_link_libraries(quadtrack_fuzz_replay_main PRIVATE quadtrack_build_flags)
endif()

# quadtrack_add_fuzzer(NAME DEPS...): fuzz_NAME in the tree's fuzz/ folder. In a libFuzzer
# tree (QUADTRACK_FUZZ) it links libFuzzer's main; else (QUADTRACK_FUZZ_REPLAY, the ASan tree
# of `make test`) it links replay_main.cpp and the ctest test FuzzCorpus.NAME replays
# corpus/NAME through it under the tree's sanitizers.
function(quadtrack_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  if(QUADTRACK_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    add_dependencies(fuzzers fuzz_${name})
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp $<TARGET_OBJECTS:quadtrack_fuzz_replay_main>)
    add_dependencies(quadtrack_tests fuzz_${name})
    add_test(NAME FuzzCorpus.${name} COMMAND fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(FuzzCorpus.${name} PROPERTIES RESOURCE_GROUPS "cores:1")
  endif()
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS} quadtrack_build_flags)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

quadtrack_add_fuzzer(scenario DEPS quadtrack::scenario)
quadtrack_add_fuzzer(faults DEPS quadtrack::scenario)
quadtrack_add_fuzzer(vio_config DEPS quadtrack::vio)
quadtrack_add_fuzzer(kalibr DEPS quadtrack::vio)
quadtrack_add_fuzzer(euroc_dataset DEPS quadtrack::vio)
quadtrack_add_fuzzer(euroc_groundtruth DEPS quadtrack::vio)
quadtrack_add_fuzzer(tum DEPS quadtrack::vio)
quadtrack_add_fuzzer(pcd DEPS quadtrack::map)
quadtrack_add_fuzzer(mavlink_frames DEPS quadtrack::mavlink)
quadtrack_add_fuzzer(tlog DEPS quadtrack::mavlink)
quadtrack_add_fuzzer(mcap DEPS quadtrack::mcap)
quadtrack_add_fuzzer(campaign_spec DEPS quadtrack::campaign)
quadtrack_add_fuzzer(campaign_csv DEPS quadtrack::viewer)
quadtrack_add_fuzzer(run_page DEPS quadtrack::viewer)

# The seed writer (not a harness, not in `fuzzers`): fuzz/make_corpus.sh runs it to write the
# seeds that only our writers make (PCD in its three encodings, MAVLink streams and .tlog
# files, MCAP files); see there.
add_executable(fuzz_seed_writer EXCLUDE_FROM_ALL seed_writer.cpp)
target_link_libraries(fuzz_seed_writer PRIVATE quadtrack::map quadtrack::mavlink quadtrack::mcap quadtrack_build_flags)
set_target_properties(fuzz_seed_writer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
