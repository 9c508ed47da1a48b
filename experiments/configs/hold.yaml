# Issue 13, stop 12: the default replan="hold" (a changed optimistic path that is still a
# valid path cheaper than the feasible one is kept until the scout's next planning step)
# against replan="frame" (the old default: re-plan at every changing frame). Every switch
# and verdict comes at the same frame for the same scout flight; the scout can fly
# another way only where several optimistic paths are optimal. This sweep counts how
# often that happens and what it does to the times. proof.yaml's 13 scenes, seeds 0-4,
# both gains that weigh the optimistic path. Printed by experiments/dev/hold_report.py.
scenes:
  - paper:map_102
  - paper:map_112
  - paper:map_122
  - "mars:1?gradient=medium&obstacles=0.23"
  - "mars:2?gradient=medium&obstacles=0.23"
  - "mars:3"
  - "mars:4?gradient=low"
  - "mars:5?gradient=high"
  - "mars:6?obstacles=0.1"
  - "mars:7?obstacles=0.3"
  - "mars:8"
  - "mars:9?gradient=high&obstacles=0.25"
  - "mars:10?gradient=low&obstacles=0.15"
maps_dir: ../shared/data/scouting-ipp-maps
methods:
  path_aware: {}
  path_aware_frame: {plugin: path_aware, replan: frame}
  proof_aware: {}
  proof_aware_frame: {plugin: proof_aware, replan: frame}
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4]
budget: 1500
arrays: false
