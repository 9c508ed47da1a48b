# Issue 10: proof-aware scouting against path-aware (our default), the clairvoyant
# oracle (a limit, not a method for users) and the lawnmower (a boustrophedon coverage
# baseline, route "lanes"; it draws no random numbers, so its seeds repeat one
# episode). The authors' cost-gradient maps and ten procedural scenes. No procedural
# scene here was used to choose proof_aware's defaults (its weights were set by reasoning
# and one map_112 seed-0 episode when it was built; its route, legs at reveal penalty 8,
# in stop 14): the tuning trials ran on mars:21-26 (experiments/dev/proof_tune.py,
# results/proof/tuning.txt). No per-run arrays; the committed folder is packed
# (scoutplan pack).
# results/sweeps/proof/summary.md says which of these runs were done (not all were).
scenes:
  - paper:map_102
  - paper:map_112
  - paper:map_122
  - "mars:1?gradient=medium&obstacles=0.23"
  - "mars:2?gradient=medium&obstacles=0.23"
  - "mars:3"
  - "mars:4?gradient=low"
  - "mars:5?gradient=high"
  - "mars:6?obstacles=0.1"
  - "mars:7?obstacles=0.3"
  - "mars:8"
  - "mars:9?gradient=high&obstacles=0.25"
  - "mars:10?gradient=low&obstacles=0.15"
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware, proof_aware, oracle, lawnmower]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
arrays: false
