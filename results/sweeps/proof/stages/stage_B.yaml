# Issue 10: proof-aware scouting against path-aware (our default) and the clairvoyant
# oracle (a limit, not a method for users). The authors' cost-gradient maps and ten
# procedural scenes; none of them was used to choose proof_aware's defaults (tuned on
# mars:21, mars:22?obstacles=0.25, mars:23?gradient=8, seed 100). No per-run arrays.
scenes:
  - paper:map_122
  - "mars:1?gradient=medium&obstacles=0.23"
  - "mars:2?gradient=medium&obstacles=0.23"
  - "mars:3"
  - "mars:4?gradient=low"
maps_dir: ../shared/data/scouting-ipp-maps
methods: [path_aware, proof_aware, oracle]
followers:
  astar: {plugin: grid_astar}
seeds: [0]
budget: 1500
arrays: false
