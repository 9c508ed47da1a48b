# Held-out check of our defaults (issue 9): ten procedural layouts never used for tuning
# (seeds 200-209; tuning used the shared maps and mars:1/mars:2), three gradients x three
# rock covers plus one at map_112's 23 %, 3 seeds each. Path-aware with our defaults
# against goal-aware (the fastest baseline on these scenes; cost-aware was slower on
# every layout tried). `python experiments/paper_tables.py heldout results/sweeps/heldout`
# prints the bars (tau* and tau_inf below goal-aware, mean coverage).
scenes:
  - "mars:200?gradient=low&obstacles=0.1"
  - "mars:201?gradient=medium&obstacles=0.1"
  - "mars:202?gradient=high&obstacles=0.1"
  - "mars:203?gradient=low&obstacles=0.2"
  - "mars:204?gradient=medium&obstacles=0.2"
  - "mars:205?gradient=high&obstacles=0.2"
  - "mars:206?gradient=low&obstacles=0.3"
  - "mars:207?gradient=medium&obstacles=0.3"
  - "mars:208?gradient=high&obstacles=0.3"
  - "mars:209?gradient=medium&obstacles=0.23"
methods: [path_aware, goal_aware]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2]
budget: 1500
arrays: false
