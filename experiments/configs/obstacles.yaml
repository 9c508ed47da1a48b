# Obstacle density (Sec. V-D, Fig. 7): 0 % to 32.6 % of the scene blocked. The authors'
# maps 110/111/113 are not in ../shared/data; one procedural soil layout with growing rock
# cover stands in (the soil does not change with the obstacle fraction; 0.23 is the
# layout of gradients.yaml and table1.yaml). Path-aware with both presets.
scenes:
  - "mars:1?gradient=medium&obstacles=0"
  - "mars:1?gradient=medium&obstacles=0.1"
  - "mars:1?gradient=medium&obstacles=0.23"
  - "mars:1?gradient=medium&obstacles=0.326"
methods:
  path_aware: {}                                   # our defaults (preset=default)
  path_aware_paper: {plugin: path_aware, preset: paper}
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
arrays: false
