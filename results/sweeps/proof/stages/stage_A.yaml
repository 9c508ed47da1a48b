# What actually ran (2026-12-16, under heavy load): stage_A.yaml (seeds 0-1, stopped after
# 13 of its 78 runs: map_102, map_112, map_122 path_aware seed 0), then stage_B.yaml (seed 0),
# into the same folder; config.json is the last stage resolved. Full plan: proof.yaml.
# Issue 10: proof-aware scouting against path-aware (our default) and the clairvoyant
# oracle (a limit, not a method for users). The authors' cost-gradient maps and ten
# procedural scenes; none of them was used to choose proof_aware's defaults (tuned on
# mars:21, mars:22?obstacles=0.25, mars:23?gradient=8, seed 100). No per-run arrays.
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
seeds: [0, 1]
budget: 1500
arrays: false
