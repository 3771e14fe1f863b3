# The five built-in scenarios, seeds 1-5, the rendered tag on truth odometry: the check that
# a change made for generated worlds leaves the paper's experiments no worse.
name: paper_scenarios
time_limit: 900
worlds:
  - scenario: paper_open_room
  - scenario: paper_obstacles
  - scenario: obstacle_course_1ms
  - scenario: obstacle_course_2ms
  - scenario: obstacle_course_2ms_arcs
seeds: [1, 2, 3, 4, 5]
variants:
  - name: tag_truth
    args: [--target, tag, --odometry, truth]
