# Issue 29, the anytime study, 2560 x 1920 (1280 m x 960 m): three held-out layouts, one
# scout seed each (an episode there takes minutes; fewer runs than the other classes).
# See anytime.yaml.
scenes:
  - "mars:315?size=2560x1920&gradient=medium&obstacles=0.2"
  - "mars:316?size=2560x1920&placement=flipped&gradient=high&obstacles=0.2"
  # Added at stop 36 (never flown before).
  - "mars:332?size=2560x1920&placement=sides&gradient=medium&obstacles=0.25"
methods: [anytime, path_aware, proof_aware, oracle, lawnmower, offline]
followers:
  astar: {plugin: grid_astar}
seeds: [0]
budget: 12000
arrays: false
