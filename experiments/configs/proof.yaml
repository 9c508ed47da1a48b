# Issue 10: proof-aware scouting against path-aware (our default) and the clairvoyant
# oracle (a limit, not a method for users). The authors' cost-gradient maps and ten
# procedural scenes; no procedural scene was used to choose proof_aware's defaults (there
# was no time for the planned tuning on mars:21-23; the defaults were set by reasoning and
# one map_112 seed-0 episode). No per-run arrays. Under the load of 2026-12-16 only part
# of it ran: stage A (all scenes, seeds 0-1) was stopped after map_112; stage B ran
# map_122 and mars:1-4 with seed 0 (see results/sweeps/proof/summary.md).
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
methods: [path_aware, proof_aware, oracle]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
budget: 1500
arrays: false
