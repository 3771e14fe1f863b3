# Compiler flags shared by every quadtrack target, as one interface library.
add_library(quadtrack_build_flags INTERFACE)
target_compile_options(quadtrack_build_flags INTERFACE -Wall -Wextra -Wpedantic)
if(QUADTRACK_WERROR)
  target_compile_options(quadtrack_build_flags INTERFACE -Werror)
endif()
if(QUADTRACK_FUZZ)
  # The fuzzing tree (fuzz/CMakeLists.txt): libFuzzer's coverage instrumentation in every
  # file (fuzzer-no-link; the harnesses link libFuzzer's main with -fsanitize=fuzzer), with
  # ASan and all of UBSan, its null and alignment checks included (the tree builds only the
  # harnesses' libraries), each finding fatal so that libFuzzer saves the input.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "QUADTRACK_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}): "
                        "configure a new tree with CC=clang CXX=clang++ (Debian's clang and libclang-rt-14-dev, "
                        "which scripts/install-deps.sh --fuzz installs), as scripts/fuzz.sh does")
  endif()
  if(NOT QUADTRACK_SANITIZE STREQUAL "OFF")
    message(FATAL_ERROR "QUADTRACK_FUZZ brings its own sanitizers (address, undefined): leave QUADTRACK_SANITIZE OFF")
  endif()
  set(_quadtrack_san -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
elseif(QUADTRACK_SANITIZE STREQUAL "thread")
  set(_quadtrack_san -fsanitize=thread -fno-omit-frame-pointer)
elseif(QUADTRACK_SANITIZE STREQUAL "address" OR QUADTRACK_SANITIZE STREQUAL "ON")
  # -fno-sanitize-recover makes UBSan findings fail the test instead of only printing.
  # UBSan's null check is left to AddressSanitizer, which reports a null dereference as a
  # SEGV with its stack: the check guards every reference binding and member access in
  # Eigen's expression templates and cost 17 % of this tree's compile time.
  # Its alignment check is left out too: it guards every load and store through a pointer
  # or reference, and cost 20 % of a suite's compile time (vio_tests' largest batch, 70.7 →
  # 56.1 s, measured side by side). What it alone would catch is a wider type read through a
  # misaligned pointer: x86-64 does those unaligned loads, but for the aligned SSE loads of
  # Eigen's fixed-size types, which fault (and AddressSanitizer reports the SEGV). Our
  # byte formats (MAVLink, MCAP, bags) assemble their integers with memcpy and shifts, and
  # the only pointer casts to wider types are the socket API's own structures.
  # -fno-sanitize-address-use-after-scope: the scope poisoning of every stack temporary
  # cost 30 % of this tree's compile time (2.5-3.5 min of `make test`'s 20 on 2 cores).
  # What it alone would catch, a reference to a temporary used after its full expression
  # (Eigen's `auto` of an expression over temporaries), GCC 12's -Wdangling-pointer (in
  # -Wall, an error here) and the Release results of the same tests also catch for the
  # cases we have met; use-after-free and overflows are still ASan's.
  set(_quadtrack_san -fsanitize=address,undefined -fno-sanitize=null,alignment -fno-sanitize-recover=all
                     -fno-sanitize-address-use-after-scope -fno-omit-frame-pointer)
elseif(QUADTRACK_SANITIZE)
  message(FATAL_ERROR "QUADTRACK_SANITIZE is '${QUADTRACK_SANITIZE}'; expected OFF, address or thread")
endif()
if(_quadtrack_san)
  target_compile_options(quadtrack_build_flags INTERFACE ${_quadtrack_san})
  target_link_options(quadtrack_build_flags INTERFACE ${_quadtrack_san})
endif()

# quadtrack_add_library(NAME SOURCES... DEPS...): one library target per module folder,
# aliased as quadtrack::NAME, with src/ as the include root ("map/voxel_grid.hpp").
function(quadtrack_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(quadtrack_${name} ${ARG_SOURCES})
  add_library(quadtrack::${name} ALIAS quadtrack_${name})
  target_include_directories(quadtrack_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(quadtrack_${name} PUBLIC ${ARG_DEPS} PRIVATE quadtrack_build_flags)
  if(name STREQUAL "cli")
    quadtrack_precompile(quadtrack_cli CLI quadtrack_cli)
  else()
    quadtrack_precompile(quadtrack_${name} CORE quadtrack_common)
  endif()
endfunction()
