# Table I on the authors' own scenes that ../shared/data has: one soil layout at three
# cost gradients (map_102: 2x, map_112: 4x, map_122: 8x C_min), every method, 5 seeds.
# The paper averages 112/212/312 over 10 seeds; 212 and 312 are not available.
scenes: [paper:map_102, paper:map_112, paper:map_122]
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware, cost_aware, frontier_cost, goal_aware, exploration]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4]
budget: 1500
# Sweep figures need only each run's history: leave paths and frames out of the files.
arrays: false
