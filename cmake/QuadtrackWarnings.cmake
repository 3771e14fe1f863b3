# Compiler flags shared by every quadtrack target, as one interface library.
add_library(quadtrack_build_flags INTERFACE)
target_compile_options(quadtrack_build_flags INTERFACE -Wall -Wextra -Wpedantic)
if(QUADTRACK_WERROR)
  target_compile_options(quadtrack_build_flags INTERFACE -Werror)
endif()
if(QUADTRACK_SANITIZE)
  # -fno-sanitize-recover makes UBSan findings fail the test instead of only printing.
  set(_quadtrack_san -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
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
endfunction()
