# Cost gradients (Sec. V-C, Fig. 6): C_max = 2x, 4x, 8x C_min on one soil layout — the
# authors' maps 102, 112, 122 — and the same study on one procedural layout (map_112's
# 23 % obstacles). Path-aware as the paper describes it and with our defaults.
scenes:
  - paper:map_102
  - paper:map_112
  - paper:map_122
  - "mars:1?gradient=low&obstacles=0.23"
  - "mars:1?gradient=medium&obstacles=0.23"
  - "mars:1?gradient=high&obstacles=0.23"
maps_dir: ../shared/data/scouting-ipp-maps
methods:
  path_aware: {}                                   # our defaults (preset=default)
  path_aware_paper: {plugin: path_aware, preset: paper}
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
arrays: false
