file(GLOB QUADTRACK_SCENARIO_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
list(SORT QUADTRACK_SCENARIO_FILES)
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp)
add_custom_command(
  OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_embedded} "-DFILES=${QUADTRACK_SCENARIO_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedScenarios.cmake
  DEPENDS ${QUADTRACK_SCENARIO_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedScenarios.cmake
  COMMENT "Embedding built-in scenarios"
  VERBATIM)
quadtrack_add_library(scenario
  SOURCES scenario.cpp scenario_writer.cpp ${_embedded}
  DEPS quadtrack::common)
