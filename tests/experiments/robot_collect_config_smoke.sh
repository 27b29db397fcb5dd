#!/usr/bin/env bash
# `assistopt robot collect --config FILE` takes the scene from the config's `sim` section
# (issue 10): a fork scrub collected with the pad-grasp config differs from the default
# scene's, the same config gives the same trial again, and a bad key is named.
set -euo pipefail
cli="$1" checks="$2" out="$3"
rm -rf "$out"
run() {  # run DIR [--config FILE]
  local dir="$1"; shift
  "$cli" robot collect --phase scrub --objects fork --trials 1 --steps 10 --out "$out/$dir" "$@" \
    > "$out.$dir.log" 2>&1 || { cat "$out.$dir.log"; exit 1; }
}
run default
run pads --config "$checks/pad_grasp.yaml"
run pads_again --config "$checks/pad_grasp.yaml"
trial=fork_t000/trial.csv
cmp -s "$out/pads/$trial" "$out/pads_again/$trial" || { echo "same config, another trial"; exit 1; }
if cmp -s "$out/default/$trial" "$out/pads/$trial"; then
  echo "the pad grasp config changed nothing"; exit 1
fi
bad="$out/bad.yaml"
sed 's/integration: implicit  #/integration: implict  #/' "$checks/pad_grasp.yaml" > "$bad"
if "$cli" robot collect --phase scrub --objects fork --trials 1 --steps 4 --out "$out/bad" \
     --config "$bad" > "$out.bad.log" 2>&1; then
  echo "a bad config was accepted"; exit 1
fi
grep -q "sim.grasp.integration: 'implict'" "$out.bad.log" || { cat "$out.bad.log"; exit 1; }
echo "robot collect --config: the scene comes from the config; bad keys are named"
