# Issue 29, the anytime study, the authors' maps: 10 scout seeds each (held out: no
# default was tuned on them). See anytime.yaml.
scenes: [paper:map_102, paper:map_112, paper:map_122]
maps_dir: ../shared/data/scouting-ipp-maps
methods: [anytime, path_aware, proof_aware, oracle, lawnmower, offline]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
arrays: false
