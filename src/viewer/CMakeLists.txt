# The replay page: its script bundled from src/viewer/web (three.js, from npm, installed by
# scripts/install-deps.sh) by esbuild into this tree's viewer/ folder at build time, with the
# page's template beside it; `quadtrack view` inlines both, with a run's files, into one HTML.
set(QUADTRACK_VIEWER_WEB ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(QUADTRACK_VIEWER_DIR ${CMAKE_BINARY_DIR}/viewer)
set(_esbuild ${QUADTRACK_VIEWER_WEB}/node_modules/.bin/esbuild)
if(NOT EXISTS ${_esbuild} OR NOT EXISTS ${QUADTRACK_VIEWER_WEB}/node_modules/three)
  message(FATAL_ERROR "The viewer's npm packages are not installed in ${QUADTRACK_VIEWER_WEB}: run scripts/install-deps.sh")
endif()
file(GLOB _viewer_sources CONFIGURE_DEPENDS ${QUADTRACK_VIEWER_WEB}/src/*.js)
add_custom_command(
  OUTPUT ${QUADTRACK_VIEWER_DIR}/viewer.js ${QUADTRACK_VIEWER_DIR}/page.html
  COMMAND ${_esbuild} ${QUADTRACK_VIEWER_WEB}/src/main.js --bundle --format=iife --minify --log-level=warning
          --outfile=${QUADTRACK_VIEWER_DIR}/viewer.js
  COMMAND ${CMAKE_COMMAND} -E copy ${QUADTRACK_VIEWER_WEB}/page.html ${QUADTRACK_VIEWER_DIR}/page.html
  DEPENDS ${_viewer_sources} ${QUADTRACK_VIEWER_WEB}/page.html ${QUADTRACK_VIEWER_WEB}/package-lock.json
  COMMENT "Bundling the replay page's script"
  VERBATIM)
add_custom_target(quadtrack_viewer_page ALL DEPENDS ${QUADTRACK_VIEWER_DIR}/viewer.js ${QUADTRACK_VIEWER_DIR}/page.html)

quadtrack_add_library(viewer
  SOURCES run_page.cpp page_server.cpp campaign_page.cpp
  DEPS quadtrack::common nlohmann_json::nlohmann_json)
target_compile_definitions(quadtrack_viewer PRIVATE QUADTRACK_VIEWER_DIR="${QUADTRACK_VIEWER_DIR}")
add_dependencies(quadtrack_viewer quadtrack_viewer_page)
