# Grid A* vs PRM* (roadmap grown once, 3 s, then re-weighted at every update) as the
# follower of a path-aware scout on map_112 (Sec. V-E compares A* and RRT*).
scenes: [paper:map_112]
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware]
followers:
  astar: {plugin: grid_astar}
  prm_3s: {plugin: ompl_prmstar, time_limit: 3.0}
seeds: [0, 1, 2]
budget: 1500
# Sweep figures need only each run's history: leave paths and frames out of the files.
arrays: false
