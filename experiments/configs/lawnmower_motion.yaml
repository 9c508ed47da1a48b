# Issue 10, stop 10: does the lawnmower's lead over path-aware scouting survive another
# motion model? Our default (v_max 10 m/s, a_max 3 m/s^2: every stop of a rest-to-rest
# flight costs 3.3 s), near-free stops (a_max 100), and the authors' code scale (v_max 8,
# a_max 100, altitude 16 m: a 32 m footprint). proof.yaml's 13 scenes, seeds 0-2 (the
# lawnmower draws no random numbers: its seeds repeat one episode). Printed by
# experiments/dev/motion_report.py into summary.md.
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
methods:
  path_aware: {}
  lawnmower: {}
  path_aware_a100: {plugin: path_aware, a_max: 100.0}
  lawnmower_a100: {plugin: lawnmower, a_max: 100.0}
  path_aware_authors: {plugin: path_aware, v_max: 8.0, a_max: 100.0, altitude: 16.0}
  lawnmower_authors: {plugin: lawnmower, v_max: 8.0, a_max: 100.0, altitude: 16.0}
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1, 2]
budget: 1500
arrays: false
