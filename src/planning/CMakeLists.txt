quadtrack_add_library(planning
  SOURCES astar.cpp bernstein.cpp boundary_split.cpp power_basis.cpp bezier_qp.cpp reference_fit.cpp time_allocation.cpp tracking_planner.cpp trajectory_metrics.cpp visible_goal.cpp qp/qp_json.cpp qp/qp_problem.cpp qp/qp_solver.cpp qp/split_constraints.cpp qp/augmented_kkt.cpp qp/block_kkt.cpp qp/dense_kkt.cpp qp/farkas_refit.cpp bezier_trajectory.cpp corridor.cpp corridor_json.cpp grid_moves.cpp jump_point_rules.cpp monotone_queue.cpp
  DEPS quadtrack::map nlohmann_json::nlohmann_json)
