# Issue 29, the anytime study, 640 x 480 part: held-out scenes never used for tuning (the
# anytime method was tuned on mars:20-29; proof_aware on mars:21-26). Five layouts with
# start and goal near opposite corners, five with other placements (the mars option
# `placement`), and the paper's infeasible box (walls around the start, or the goal),
# two scout seeds each: 10 runs per method and class. Classes, bars and the limit:
# `python experiments/anytime_report.py results/sweeps/anytime` (results/sweeps/anytime/report.md).
scenes:
  - "mars:300?gradient=medium&obstacles=0.2"
  - "mars:301?gradient=low&obstacles=0.3"
  - "mars:302?gradient=high&obstacles=0.1"
  - "mars:303?gradient=medium&obstacles=0.25"
  - "mars:304?gradient=high&obstacles=0.2"
  - "mars:305?placement=flipped&gradient=medium&obstacles=0.2"
  - "mars:306?placement=sides&gradient=high&obstacles=0.2"
  - "mars:307?placement=vertical&gradient=low&obstacles=0.25"
  - "mars:308?placement=random&gradient=medium&obstacles=0.15"
  - "mars:309?placement=random&gradient=high&obstacles=0.3"
  - "box:closed?seed=300"
  - "box:closed?seed=301&around=goal"
  - "box:closed?seed=302"
  - "box:closed?seed=303&around=goal"
  - "box:closed?seed=304"
methods: [anytime, path_aware, proof_aware, oracle, lawnmower, offline]
followers:
  astar: {plugin: grid_astar}
seeds: [0, 1]
budget: 1500
arrays: false
