configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/common/version.hpp @ONLY)
quadtrack_add_library(common
  SOURCES yaml_reader.cpp file_io.cpp line_file.cpp base64.cpp xml_escape.cpp pinhole_camera.cpp rotation.cpp dense_solvers.cpp serial_worker.cpp
  DEPS Eigen3::Eigen yaml-cpp fmt::fmt Threads::Threads)
target_include_directories(quadtrack_common PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
