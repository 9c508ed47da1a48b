# Obstacle density (Sec. V-D): 0% to 32.6% of the scene blocked. The authors' maps
# 110/111/113 are not in ../shared/data; one procedural soil layout with growing rock
# cover stands in (the soil does not change with the obstacle fraction).
scenes:
  - "mars:1?obstacles=0"
  - "mars:1?obstacles=0.1"
  - "mars:1?obstacles=0.23"
  - "mars:1?obstacles=0.326"
methods: [path_aware]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
