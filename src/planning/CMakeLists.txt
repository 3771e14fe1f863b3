quadtrack_add_library(planning
  SOURCES astar.cpp corridor.cpp corridor_json.cpp monotone_queue.cpp
  DEPS quadtrack::map nlohmann_json::nlohmann_json)
