quadtrack_add_library(plot
  SOURCES svg_document.cpp svg_file.cpp axis_ticks.cpp figure_parts.cpp line_plot.cpp scene_plot.cpp
  DEPS quadtrack::common Eigen3::Eigen fmt::fmt)
