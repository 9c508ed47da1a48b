# The paper's Table I: every method on three scenes, 10 seeds each (Sec. V-B).
# The authors' scenes 212 and 312 are not in ../shared/data, so two procedural scenes
# with map_112's obstacle density (23%) and medium gradient stand in for them.
# The paper reports N/A for frontier_cost on its scenes; here every method, frontier_cost
# included, reaches OPTIMAL in all 30 of its runs (results/sweeps/table1, latest at
# 998 scout seconds). The budget of 1500 scout seconds only caps a run that would not
# finish (BUDGET_EXHAUSTED).
scenes:
  - paper:map_112
  - "mars:1?gradient=medium&obstacles=0.23"
  - "mars:2?gradient=medium&obstacles=0.23"
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware, cost_aware, frontier_cost, goal_aware, exploration]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
