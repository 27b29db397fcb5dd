#!/usr/bin/env bash
# Every washing ablation under a results folder (each folder with a washing.json: the main
# ablation and every check of issue 11) in one table per phase, each row against its own
# run's No BP row on issue 11's goal (`assistopt robot summary`).
#   scripts/robot_summary.sh [RESULTS (results/robot)] [OUT (RESULTS/summary.md)]
set -euo pipefail
cd "$(dirname "$0")/.."
results=${1:-results/robot}
out=${2:-$results/summary.md}
assistopt=$(realpath "${ASSISTOPT:-build/experiments/assistopt}")
out=$(realpath -m "$out")
cd "$results"  # rows named by their folder under RESULTS
mapfile -t folders < <(find . -name washing.json -printf '%h\n' | sed 's|^\./||' | LC_ALL=C sort)
if ((${#folders[@]} == 0)); then
  echo "robot_summary.sh: no washing.json under $results" >&2
  exit 1
fi
"$assistopt" robot summary --results "${folders[@]}" --out "$out" > /dev/null
echo "wrote $out (${#folders[@]} ablations)"
