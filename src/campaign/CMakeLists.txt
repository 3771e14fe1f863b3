# Many runs as separate processes (POSIX spawn), and their table and report.
quadtrack_add_library(campaign
  SOURCES campaign_spec.cpp process_pool.cpp campaign_runner.cpp campaign_report.cpp
  DEPS quadtrack::worldgen quadtrack::plot quadtrack::viewer nlohmann_json::nlohmann_json)
