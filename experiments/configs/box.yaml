# Stopping criteria (Sec. V-F, Fig. 10): the open box (optimal path proven after exploring
# ~16% of the free space) and the closed box (infeasibility proven after ~18% of the
# scene), path-aware as the paper describes it and with our defaults. The authors count
# the free space reachable from the start (record field reachable_coverage).
scenes: [paper:map_115, paper:map_116, "box:open", "box:closed"]
maps_dir: ../shared/data/scouting-ipp-maps
methods:
  path_aware: {}                                   # our defaults (preset=default)
  path_aware_paper: {plugin: path_aware, preset: paper}
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
# Sweep figures need only each run's history: leave paths and frames out of the files.
arrays: false
