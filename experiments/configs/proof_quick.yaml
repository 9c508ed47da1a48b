# Issue 10, the quick check after the scorer fix (700020e): before it, proof_aware and
# the oracle scored footprints with path-aware's sparse sum and acted exactly as
# path_aware. The scenes of proof.yaml, path_aware against proof_aware (defaults, never
# tuned on these scenes), seeds 0-1 only (the CPU left in the session); proof.yaml is the
# full plan (10 seeds, with the oracle).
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
methods: [path_aware, proof_aware]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1]
budget: 1500
arrays: false
