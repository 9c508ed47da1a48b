# The follower study (Sec. V-E, Fig. 9): grid A* against the asymptotically optimal
# followers as the follower of a path-aware scout, on the authors' three cost gradients
# and two procedural scenes (the stand-ins of table1.yaml), 10 seeds.
# Budgets are sample counts, not seconds, so that one seed gives one result anywhere:
#   rrtstar: 1000 new samples per call into trees kept across the episode
#            (planners/rrtstar.py); re-planned at the scout's planning steps;
#   prmstar: one roadmap of 16000 milestones per episode, re-weighted per call;
#   ompl_rrtstar: OMPL's own RRT* with its defaults (issue 30): a fresh tree of 4000
#            iterations per call (growing on by rounds of 4000, at most 8, until it has a
#            path), competing with its earlier answers re-scored on the new map.
scenes:
  - paper:map_102
  - paper:map_112
  - paper:map_122
  - "mars:1?gradient=medium&obstacles=0.23"
  - "mars:2?gradient=medium&obstacles=0.23"
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware]
followers:
  astar: {plugin: grid_astar}
  rrtstar: {plugin: rrtstar, iterations: 1000}
  prmstar: {plugin: ompl_prmstar, iterations: 16000}
  ompl_rrtstar: {plugin: ompl_rrtstar, iterations: 4000}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
# Sweep figures need only each run's history: leave paths and frames out of the files.
arrays: false
