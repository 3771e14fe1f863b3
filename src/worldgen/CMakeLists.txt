quadtrack_add_library(worldgen
  SOURCES floor_map.cpp world_generator.cpp
  DEPS quadtrack::scenario quadtrack::sim)
