# The paper's two experiments flown on the VIO (the default odometry) with the rendered tag,
# seeds 1-10: the check that planning changes measured on truth odometry hold on the estimate.
#   quadtrack campaign campaigns/paper_vio.yaml -j 2 --out runs/paper_vio
name: paper_vio
time_limit: 1200
worlds:
  - scenario: paper_open_room
  - scenario: paper_obstacles
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
variants:
  - name: tag_vio
    args: [--target, tag, --odometry, vio]
