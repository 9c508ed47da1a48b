# Table I with the paper preset (Sec. V-B): path-aware as the paper describes it and every
# baseline with the same planner (Schmid et al.'s tree route, no reveal penalty), on the
# authors' 102/112/122 and the two procedural stand-ins of table1.yaml. The same methods
# with our defaults are in table1.yaml / paper_maps.yaml; `experiments/paper_tables.py table1`
# puts them side by side (results/paper/table1_presets.md).
scenes:
  - paper:map_102
  - paper:map_112
  - paper:map_122
  - "mars:1?gradient=medium&obstacles=0.23"
  - "mars:2?gradient=medium&obstacles=0.23"
maps_dir: ../shared/data/scouting-ipp-maps
methods:
  path_aware_paper: {plugin: path_aware, preset: paper}
  goal_aware_paper: {plugin: goal_aware, preset: paper}
  exploration_paper: {plugin: exploration, preset: paper}
  cost_aware_paper: {plugin: cost_aware, preset: paper}
  frontier_cost_paper: {plugin: frontier_cost, preset: paper}
followers:
  astar: {plugin: grid_astar}
# 10 seeds as the paper's Table I. Seeds 0-4 ran in one session and 5-9 in the next (the
# sweep resumed the packed folder; every baseline with the paper preset explores nearly
# the whole scene, ~15-40 s of CPU a run).
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
arrays: false
