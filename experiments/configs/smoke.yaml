# A sweep that runs in seconds: checks the whole pipeline (scenes, scout, sweep, plot).
#   scoutplan sweep experiments/configs/smoke.yaml --out /tmp/smoke && scoutplan plot /tmp/smoke
scenes: ["mars:2?size=64x48&resolution=2", "box:closed?size=64x48&resolution=5"]
methods: [path_aware, goal_aware, exploration]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2]
