#!/usr/bin/env bash
# Regenerate everything under results/ from the committed scripts and configs.
# Needs ../shared/data beside the checkout. Many hours on 2 cores (the studies and the
# scale part the most); every sweep and bench_scale.py file resumes where it stopped, so
# delete a folder or file to measure it afresh. Scripts under experiments/dev/ answered
# one question each (experiments/dev/README.md); those whose output is kept run here.
#   bash experiments/reproduce.sh            # all
#   bash experiments/reproduce.sh episodes   # one part: episodes|sweeps|studies|proof|anytime|bench|scale|gym
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
SP=.venv/bin/scoutplan
MAPS=../shared/data/scouting-ipp-maps
part=${1:-all}

if [[ $part == all || $part == episodes ]]; then
  mkdir -p results/episodes
  # one episode per authors' map: JSON with arrays, picture, bounds figure, GIF
  rm -f results/episodes/map_1*.json
  $PY experiments/make_episode_gifs.py --maps-dir $MAPS --out results/episodes
  $SP run --scene default --seed 0 -q --out results/episodes/default.json \
    --plot results/episodes/default.png
fi

if [[ $part == all || $part == sweeps ]]; then
  for cfg in paper_maps box followers_small table1 followers; do
    $SP sweep experiments/configs/$cfg.yaml --out results/sweeps/$cfg --jobs 2
    $SP pack results/sweeps/$cfg  # one runs.jsonl.gz: what git keeps
    $SP plot results/sweeps/$cfg --out results/sweeps/$cfg/figures
  done
  # A* vs RRT* on one episode (with arrays) and the follower study's figures and table;
  # path_aware by name (the default method is anytime since issue 29).
  ep=results/sweeps/followers/episodes
  mkdir -p $ep
  $SP run --scene paper:map_112 --maps-dir $MAPS --method path_aware --follower grid_astar \
    --seed 0 -q --out $ep/map_112_astar.json
  $SP run --scene paper:map_112 --maps-dir $MAPS --method path_aware --follower rrtstar \
    --follower-option iterations=1000 --seed 0 -q --out $ep/map_112_rrtstar.json
  $PY experiments/plot_followers.py --maps-dir $MAPS \
    --episodes $ep/map_112_astar.json $ep/map_112_rrtstar.json \
    --sweep results/sweeps/followers --out results/sweeps/followers/figures
fi

if [[ $part == all || $part == studies ]]; then
  # The paper's evaluation with both presets (issue 9): Fig. 6, Fig. 7, Fig. 10, Table I.
  # Several hours on 2 cores; each sweep resumes where it stopped.
  for cfg in box gradients obstacles table1_paper heldout; do
    $SP sweep experiments/configs/$cfg.yaml --out results/sweeps/$cfg --jobs 2
    $SP pack results/sweeps/$cfg  # one runs.jsonl.gz: what git keeps
    $SP plot results/sweeps/$cfg --out results/sweeps/$cfg/figures
  done
  # Fig. 10: the explored area at termination, seed 0, both presets.
  tmp=$(mktemp -d)
  for m in map_115 map_116; do
    for preset in default paper; do
      $SP run --scene paper:$m --maps-dir $MAPS --method path_aware --seed 0 -q \
        --scout-option preset=$preset \
        --out "$tmp/$m.json" --plot results/sweeps/box/figures/explored_${m}_$preset.png
    done
  done
  rm -rf "$tmp"
  $PY experiments/paper_tables.py density results/sweeps/obstacles \
    --out results/sweeps/obstacles/figures/density.png
  $PY experiments/paper_tables.py gradients results/sweeps/gradients \
    --out results/sweeps/gradients/figures/gradients.png
  T1="results/sweeps/gradients results/sweeps/table1 results/sweeps/table1_paper results/sweeps/paper_maps"
  $PY experiments/paper_tables.py table1 $T1 --out results/paper/table1_presets.md
  $PY experiments/paper_tables.py claims $T1 results/sweeps/box results/sweeps/obstacles \
    --out results/paper/claims.md
  for study in gradients obstacles; do
    $PY experiments/paper_tables.py scenes results/sweeps/$study \
      --out results/sweeps/$study/taus.md
  done
  # Our defaults on layouts never used for tuning, against the baselines.
  $PY experiments/paper_tables.py heldout results/sweeps/heldout \
    --out results/sweeps/heldout/bars.md
  # Our design choices one at a time (the scout's ablation).
  $PY experiments/ablation_scout.py --maps-dir $MAPS --out results/ablation/ablation_scout.txt
  # replan="hold" (the default) against replan="frame", same episodes counted.
  $SP sweep experiments/configs/hold.yaml --out results/sweeps/hold --jobs 2
  $SP pack results/sweeps/hold
  $PY experiments/dev/hold_report.py results/sweeps/hold
fi

if [[ $part == all || $part == proof ]]; then
  # Issue 10: proof_aware vs path_aware vs the oracle and the lawnmower; no per-run
  # arrays kept in git.
  $SP sweep experiments/configs/proof.yaml --out results/sweeps/proof --jobs 2
  $SP pack results/sweeps/proof
  $PY experiments/proof_report.py results/sweeps/proof --maps-dir $MAPS
  # The lawnmower against path_aware under three motion models.
  $SP sweep experiments/configs/lawnmower_motion.yaml --out results/sweeps/lawnmower_motion \
    --jobs 2
  $SP pack results/sweeps/lawnmower_motion
  $PY experiments/dev/motion_report.py results/sweeps/lawnmower_motion
  # Seed 4: its proof_aware / path_aware tau_inf ratio (0.489) is the nearest to map_102's
  # mean (0.489) in the proof study.
  $PY experiments/plot_proof.py --scene paper:map_102 --seed 4 --maps-dir $MAPS \
    --out results/proof
  # The tuning trials that set proof_aware's defaults (scenes not in proof.yaml).
  $PY experiments/dev/proof_tune.py run --out results/proof/tuning.jsonl
  $PY experiments/dev/proof_tune.py summary results/proof/tuning.jsonl > results/proof/tuning.txt
  # The same terrains with other start and goal placements (no default tuned on them).
  $PY experiments/dev/proof_placements.py run --out results/proof/placements.jsonl
  $PY experiments/dev/proof_placements.py summary results/proof/placements.jsonl \
    > results/proof/placements.txt
fi

if [[ $part == all || $part == anytime ]]; then
  # Issue 29: the anytime scout, the offline planner and the lower bound against the
  # other methods on held-out scenes of four classes (an hour and a half on 2 cores, most
  # of it at 2560 x 1920); the report, the bounds per scene and the tau_1-vs-tau_inf figure.
  for cfg in anytime anytime_paper anytime_1280 anytime_2560; do
    out=results/sweeps/anytime/$(case $cfg in anytime) echo 640;; *) echo ${cfg#anytime_};; esac)
    $SP sweep experiments/configs/$cfg.yaml --out $out --jobs 2 --run-timeout 2400
    $SP pack $out
  done
  $PY experiments/anytime_report.py results/sweeps/anytime
  # The anytime scout's tuning trials (mars:20-29, none of the study's scenes).
  tune=$(mktemp -d)/anytime_tuning.jsonl  # the trials' records are not kept in git
  $PY experiments/dev/anytime_tune.py run --out "$tune"
  {
    echo "# python experiments/dev/anytime_tune.py run --out anytime_tuning.jsonl && python experiments/dev/anytime_tune.py summary anytime_tuning.jsonl"
    $PY experiments/dev/anytime_tune.py summary "$tune"
  } > results/proof/anytime_tuning.txt
  # What a clairvoyant could do after the anytime scout's first path.
  rm -f results/proof/anytime_limit.jsonl
  SCOUTPLAN_MAPS=$MAPS $PY experiments/anytime_limit.py --out results/proof/anytime_limit.jsonl
  $PY experiments/anytime_limit.py --out results/proof/anytime_limit.jsonl --summary \
    > results/proof/anytime_limit.txt
  # The anytime scout's speed beside path_aware's, in the same run.
  rm -f results/scale/anytime.jsonl  # bench_scale appends
  # (five rounds at 640 x 480: one short episode's timing scatters with the load)
  $PY experiments/bench_scale.py --methods path_aware anytime --runs 640x480:0,1 --repeat 5 \
    --out results/scale/anytime.jsonl
  $PY experiments/bench_scale.py --methods path_aware anytime --runs 2560x1920:0 \
    --out results/scale/anytime.jsonl
  $PY experiments/bench_scale.py --out results/scale/anytime.jsonl --table \
    > results/scale/anytime.txt
  # How tight the lower bound is on the tuning scenes, and its wall time.
  $PY experiments/bench_bound.py --tightness --out results/proof/bound_tightness.txt
fi

if [[ $part == all || $part == bench ]]; then
  # Speed: timings depend on the machine and its load; the scripts print ratios against
  # a reference measured in the same run.
  mkdir -p results/bench results/ompl
  $PY experiments/bench_grid_astar.py --out results/bench/bench_grid_astar.txt
  $PY experiments/bench_scout.py --maps-dir $MAPS --out results/bench/bench_scout.txt
  $PY experiments/bench_scout.py --maps-dir $MAPS --maps map_112 --seeds 3 \
    --method path_aware proof_aware --out results/bench/bench_scout_proof.txt
  $PY experiments/bench_followers.py --maps-dir $MAPS \
    --out results/bench/bench_followers.txt --log results/bench/bench_followers.log
  $PY experiments/bench_followers.py --maps-dir $MAPS \
    --scene "mars:1?gradient=medium&obstacles=0.23" --out results/bench/bench_followers_mars1.txt
  $PY experiments/bench_ompl.py --out results/ompl/ompl_bench.json | tee results/ompl/ompl_bench.txt
  $PY experiments/plot_convergence.py results/ompl/ompl_bench.json \
    --out results/ompl/ompl_convergence --reuse-out results/ompl/ompl_reuse
fi

if [[ $part == all || $part == scale ]]; then
  # Whole episodes on mars:1 at 640x480 to 2560x1920 (issue 13), against the code of the
  # day issue 13 was filed (33ab95e, a detached worktree beside this checkout, put first
  # on PYTHONPATH by bench_scale.py), alternating in one run. Hours on 2 cores.
  ref=../scoutplan-33ab95e
  [[ -d $ref ]] || git worktree add --detach "$ref" 33ab95e
  $PY experiments/bench_scale.py --out results/scale/auto_step.jsonl \
    --runs 2560x1920:0,1 640x480:0,1 1280x960:0,1 --ref "$ref"
  $PY experiments/bench_scale.py --out results/scale/auto_step.jsonl --table \
    > results/scale/auto_step.txt
  $PY experiments/plot_scale.py results/scale/auto_step.jsonl results/scale/auto_step.png
  # replan="auto" (per step above AUTO_STEP_CELLS) against per frame, held-out seeds.
  $PY experiments/bench_scale.py --out results/scale/auto_step_heldout.jsonl \
    --runs 2560x1920:2,3 --replan hold --ref .
  $PY experiments/bench_scale.py --out results/scale/auto_step_heldout.jsonl --table \
    > results/scale/auto_step_heldout.txt
  # grid A*'s repair cap (_MAX_REPAIR): fitted on seeds 2 and 3, seeds 0 and 1 held out.
  $PY experiments/dev/bench_field_repair.py --size 1280x960 --seeds 2 3 \
    --out results/scale/field_repair.txt
  $PY experiments/dev/bench_field_repair.py --size 1280x960 --seeds 0 1 \
    --out results/scale/field_repair_heldout.txt
fi

if [[ $part == all || $part == gym ]]; then
  # The Gymnasium environment's speed, and PPO (extras gym and learn; about an hour on one
  # core; --resume continues a stopped run from results/gym).
  mkdir -p results/gym
  $PY experiments/bench_env.py > results/gym/bench_env.txt
  $PY experiments/train_scout.py --steps 256000 --held-out 16 --out results/gym \
    2>&1 | tee results/gym/train_log.txt
fi
