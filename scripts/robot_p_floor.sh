#!/usr/bin/env bash
# Issue 11 diagnostic: could any control have kept the model under the abort level?
# 14 No BP episodes per phase without the abort (the 7 test dishes x scenes 6001-6002, a range
# neither the data nor the ablation used; model seed (k mod 3) + 1 of the paper config's
# prepare), their traces, then `assistopt robot p-floor` on them.
#   scripts/robot_p_floor.sh [PREPARED (results/robot)] [OUT (results/robot/p_floor)]
set -euo pipefail
cd "$(dirname "$0")/.."
prepared=${1:-results/robot}
out=${2:-results/robot/p_floor}
assistopt=build/experiments/assistopt
mkdir -p "$out/traces" "$out/episodes"
i=0
for phase in rinse scrub; do
  for object in test_round_plate flat_bowl rice_bowl square_plate rectangle_plate \
                test_ellipse_dish test_fork; do
    for seed in 6001 6002; do
      k=$((i % 3 + 1))
      i=$((i + 1))
      name=${phase}_${object}_s${seed}_t${k}
      "$assistopt" robot wash --phase "$phase" --model "$prepared/$phase/models/model_seed$k.model" \
        --object "$object" --condition no_bp --seed "$seed" --config experiments/robot/paper.yaml \
        --abort-threshold 1 --out "$out/episodes/$name" > /dev/null
      mv "$out/episodes/$name/trace.csv" "$out/traces/${name}_no_bp_nsgd.csv"
      rm -f "$out/episodes/$name/frames.png"  # episode.json stays (metrics, seeds, git SHA)
    done
  done
done
"$assistopt" robot p-floor --prepared "$prepared" --traces "$out/traces" --condition no_bp \
  --out "$out/p_floor"
