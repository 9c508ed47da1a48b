# A* vs RRT* follower (Sec. V-E). Two ids of one planner can sit side by side, e.g. RRT*
# with two time limits. The RRT* follower replans at every update: keep its limit short.
scenes: [paper:map_112]
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware]
followers:
  astar: {plugin: grid_astar}
  rrt_1s: {plugin: ompl_rrtstar, time_limit: 1.0}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
