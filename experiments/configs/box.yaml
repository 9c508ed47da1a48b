# Stopping criteria (Sec. V-F): the open box (optimal path proven after exploring ~16%
# of the free space) and the closed box (infeasibility proven after ~18% of the scene).
scenes: [paper:map_115, paper:map_116, "box:open", "box:closed"]
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
# Sweep figures need only each run's history: leave paths and frames out of the files.
arrays: false
