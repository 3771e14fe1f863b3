# libFuzzer harnesses (issue 23): one per parser of input a user or a wire hands us,
# fuzz_NAME.cpp, with its seeds in corpus/NAME/. Two trees add this folder:
# - QUADTRACK_FUZZ (clang): every library compiles with -fsanitize=fuzzer-no-link,address,
#   undefined (cmake/QuadtrackWarnings.cmake) and each harness is an executable fuzz_NAME
#   linking libFuzzer's main with -fsanitize=fuzzer,address,undefined. `fuzzers` builds them
#   all and only the libraries they need; scripts/fuzz.sh (make fuzz, make fuzz-smoke)
#   builds the tree build-fuzz and runs them.
# - QUADTRACK_FUZZ_REPLAY (make test's GCC ASan tree): every harness goes into the one
#   executable fuzz_replay, which replays the corpora as ctest tests (below).

if(QUADTRACK_FUZZ)
  add_custom_target(fuzzers)
endif()

# quadtrack_add_fuzzer(NAME DEPS...): in a libFuzzer tree (QUADTRACK_FUZZ), the executable
# fuzz_NAME in the tree's fuzz/ folder, linking libFuzzer's main. Else (QUADTRACK_FUZZ_REPLAY,
# the ASan tree of `make test`) fuzz_NAME.cpp joins the one executable fuzz/fuzz_replay with
# its entry points renamed (one link instead of fourteen), and the ctest test FuzzCorpus.NAME
# replays corpus/NAME through it under the tree's sanitizers.
function(quadtrack_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  if(QUADTRACK_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    add_dependencies(fuzzers fuzz_${name})
    target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS} quadtrack_build_flags)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    return()
  endif()
  add_library(fuzz_harness_${name} OBJECT fuzz_${name}.cpp)
  target_compile_definitions(fuzz_harness_${name} PRIVATE LLVMFuzzerTestOneInput=quadtrack_fuzz_one_input_${name}
                                                          LLVMFuzzerInitialize=quadtrack_fuzz_initialize_${name})
  target_include_directories(fuzz_harness_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_harness_${name} PRIVATE ${ARG_DEPS} quadtrack_build_flags)
  set_property(DIRECTORY APPEND PROPERTY QUADTRACK_FUZZ_HARNESSES ${name})
  set_property(DIRECTORY APPEND PROPERTY QUADTRACK_FUZZ_HARNESS_DEPS ${ARG_DEPS})
  add_test(NAME FuzzCorpus.${name} COMMAND fuzz_replay ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(FuzzCorpus.${name} PROPERTIES RESOURCE_GROUPS "cores:1")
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

# The replay executable: every harness's objects, and a table of their renamed entry points
# (replay_harnesses.cpp, written here from the list above) for replay_main.cpp to pick from.
if(NOT QUADTRACK_FUZZ)
  get_property(harnesses DIRECTORY PROPERTY QUADTRACK_FUZZ_HARNESSES)
  get_property(harness_deps DIRECTORY PROPERTY QUADTRACK_FUZZ_HARNESS_DEPS)
  list(REMOVE_DUPLICATES harness_deps)
  set(declarations "")
  set(rows "")
  foreach(name IN LISTS harnesses)
    string(APPEND declarations "extern \"C\" int quadtrack_fuzz_one_input_${name}(const std::uint8_t*, std::size_t);\n")
    string(APPEND declarations "extern \"C\" __attribute__((weak)) int quadtrack_fuzz_initialize_${name}(int*, char***);\n")
    string(APPEND rows "      {\"${name}\", &quadtrack_fuzz_one_input_${name}, &quadtrack_fuzz_initialize_${name}},\n")
  endforeach()
  list(LENGTH harnesses harness_count)
  set(table "${CMAKE_CURRENT_BINARY_DIR}/replay_harnesses.cpp")
  file(CONFIGURE OUTPUT "${table}" CONTENT [=[// Written by fuzz/CMakeLists.txt: the harnesses of fuzz_replay, by name.
#include "replay_harnesses.hpp"

@declarations@
namespace quadtrack::fuzz {

std::span<const ReplayHarness> replayHarnesses() {
  static constexpr ReplayHarness kHarnesses[@harness_count@] = {
@rows@  };
  return kHarnesses;
}

}  // namespace quadtrack::fuzz
]=] @ONLY)
  set(harness_objects "")
  foreach(name IN LISTS harnesses)
    list(APPEND harness_objects $<TARGET_OBJECTS:fuzz_harness_${name}>)
  endforeach()
  add_executable(fuzz_replay replay_main.cpp "${table}" ${harness_objects})
  target_include_directories(fuzz_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_replay PRIVATE ${harness_deps} quadtrack_build_flags)
  set_target_properties(fuzz_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(quadtrack_tests fuzz_replay)
endif()

# The seed writer (not a harness, not in `fuzzers`): fuzz/make_corpus.sh runs it to write the
# seeds that only our writers make (PCD in its three encodings, MAVLink streams and .tlog
# files, MCAP files); see there.
add_executable(fuzz_seed_writer EXCLUDE_FROM_ALL seed_writer.cpp)
target_link_libraries(fuzz_seed_writer PRIVATE quadtrack::map quadtrack::mavlink quadtrack::mcap quadtrack_build_flags)
set_target_properties(fuzz_seed_writer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
