quadtrack_add_library(map
  SOURCES voxel_grid.cpp pcd_io.cpp
  DEPS quadtrack::common)
