#!/usr/bin/env bash
# `assistopt robot reproduce --quick` end to end through the CLI (issue 11): prepare, the
# ablation and the figures; every output named in robot/README.md must be there.
set -euo pipefail
cli="$1" config="$2" out="$3"
rm -rf "$out"
"$cli" robot reproduce --config "$config" --out "$out" --quick > "$out.log" 2>&1 || {
  tail -20 "$out.log"; exit 1; }
for f in data.md data.json labelling.md labelling.json dirt.md rinse/models/model_seed1.model \
         scrub/models/model_seed1.model washing/washing.md washing/washing.json \
         washing/fig20_rinse_frames.png washing/fig21_scrub_frames.png; do
  [[ -s "$out/$f" ]] || { echo "missing: $out/$f"; tail -20 "$out.log"; exit 1; }
done
# Resumable: a second ablation runs nothing again.
"$cli" robot ablation --config "$config" --prepared "$out" --out "$out/washing" --quick > "$out.log2" 2>&1
grep -q "(8 episodes, 8 resumed)" "$out.log2" || { cat "$out.log2"; exit 1; }
echo "robot reproduce --quick: every output written; the ablation resumes"
