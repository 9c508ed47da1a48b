# Issue 29, the anytime study, 1280 x 960 (640 m x 480 m): ten held-out layouts, five
# placements among them, two scout seeds each. See anytime.yaml.
scenes:
  - "mars:310?size=1280x960&gradient=medium&obstacles=0.2"
  - "mars:311?size=1280x960&gradient=high&obstacles=0.25"
  - "mars:312?size=1280x960&gradient=low&obstacles=0.15"
  - "mars:313?size=1280x960&placement=sides&gradient=medium&obstacles=0.2"
  - "mars:314?size=1280x960&placement=random&gradient=high&obstacles=0.2"
  # Added at stop 36 (never flown before).
  - "mars:327?size=1280x960&gradient=high&obstacles=0.2"
  - "mars:328?size=1280x960&gradient=medium&obstacles=0.25"
  - "mars:329?size=1280x960&placement=flipped&gradient=low&obstacles=0.2"
  - "mars:330?size=1280x960&placement=vertical&gradient=medium&obstacles=0.15"
  - "mars:331?size=1280x960&placement=random&gradient=medium&obstacles=0.3"
methods: [anytime, path_aware, proof_aware, oracle, lawnmower, offline]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1]
budget: 4000
arrays: false
