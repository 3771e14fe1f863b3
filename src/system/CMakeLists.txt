quadtrack_add_library(system
  SOURCES planning_map.cpp sim_setup.cpp
  DEPS quadtrack::planning quadtrack::target quadtrack::sim quadtrack::scenario quadtrack::map)
