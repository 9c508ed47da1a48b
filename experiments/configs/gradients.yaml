# Cost gradients (Sec. V-C): C_max = 2x, 4x, 8x C_min on one soil layout — the authors'
# maps 102, 112, 122 — plus the same study on a procedural scene.
scenes:
  - paper:map_102
  - paper:map_112
  - paper:map_122
  - "mars:1?gradient=low"
  - "mars:1?gradient=medium"
  - "mars:1?gradient=high"
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware, goal_aware]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
