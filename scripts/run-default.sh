#!/usr/bin/env bash
# The README's main command: installs and builds (scripts/setup.sh), then runs the main job on
# the bundled defaults: `vbc run`, which imitates the bundled demonstration (assets/demo/) with
# the bundled model (assets/models/default/, when present) in simulation and writes out/run/
# (report.json, annotated.mp4, rollout.mp4, wrist.mp4, servo.png).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
"$root/scripts/setup.sh" "$build_dir"
out="$root/out/run"
status=0
"$root/$build_dir/bin/vbc" run --out "$out" || status=$?
if [[ $status -eq 3 ]]; then
  echo "vbc run: a demonstrated step was not achieved in simulation (see $out/report.json)"
elif [[ $status -ne 0 ]]; then
  exit "$status"
fi
echo "wrote $out/report.json, annotated.mp4, rollout.mp4, wrist.mp4, servo.png"
exit "$status"
