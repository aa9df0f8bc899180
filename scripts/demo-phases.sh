#!/usr/bin/env bash
# Scores `vbc run`'s action recognition on recorded demonstrations it has not seen: records
# COUNT sort3 episodes from SEED with the scripted demonstrator (as scripts/make-demo.sh records
# the bundled demo), re-encodes each scene video as the bundled demo is (H.264, crf 26), runs
# `vbc run --no-execute` on it with the bundled model, and counts the (object, phase) pairs of
# the episode's frames.csv whose decoded start (report.json demo.objects[].model_phase_first_s)
# lies within 1 s of the label's. Prints one line per episode, then per phase and in all.
#
# Usage: scripts/demo-phases.sh [SEED (16000)] [COUNT (10)]
# Environment: VBC_BUILD_DIR [build], WORK [<build>/demo-phases], JOBS [2] collectors.
# Needs ffmpeg and jq (scripts/setup.sh installs both). About 20 s per episode on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
vbc="$root/$build_dir/bin/vbc"
seed="${1:-16000}"
count="${2:-10}"
work="${WORK:-$root/$build_dir/demo-phases}"
scenario="$root/assets/scenarios/sort3.yaml"
[[ -x "$vbc" ]] || { echo "demo-phases: $vbc not found (build first, or set VBC_BUILD_DIR)" >&2; exit 1; }
export OMP_WAIT_POLICY=PASSIVE
mkdir -p "$work"

"$vbc" --log-level warn collect --scenario "$scenario" --policy scripted --episodes "$count" --seed "$seed" \
  --jobs "${JOBS:-2}" --out "$work/data" >"$work/collect.log" 2>&1

found=0 total=0
declare -A phase_found phase_total
for episode in "$work"/data/episodes/*/; do
  name=$(basename "$episode")
  ffmpeg -loglevel error -y -i "$episode/scene.mp4" -c:v libx264 -preset slow -crf 26 -pix_fmt yuv420p \
    -fps_mode passthrough -an "$work/$name.mp4"
  "$vbc" --log-level warn run --video "$work/$name.mp4" --camera "$root/assets/demo/camera.xml" \
    --scene "$root/assets/demo/scene.yaml" --scenario "$scenario" --no-execute --out "$work/run_$name" \
    >"$work/run_$name.log" 2>&1 || true
  # "object phase label_s decoded_s" for every labelled (object, phase); decoded "null" when none.
  pairs=$(join <(awk -F, 'NR > 1 && $4 != "" && !seen[$4 " " $3]++ { print $4 "/" $3, $2 }' "$episode/frames.csv" | sort) \
                <(jq -r '.demo.objects[] | .object as $o | .model_phase_first_s | to_entries[] | "\($o)/\(.key) \(.value)"' \
                    "$work/run_$name/report.json" | sort))
  n=0 ok=0
  while read -r key label decoded; do
    phase=${key#*/}
    n=$((n + 1)); phase_total[$phase]=$(( ${phase_total[$phase]:-0} + 1 ))
    if [[ "$decoded" != null ]] && awk -v a="$label" -v b="$decoded" 'BEGIN { d = a - b; exit !(d <= 1 && d >= -1) }'; then
      ok=$((ok + 1)); phase_found[$phase]=$(( ${phase_found[$phase]:-0} + 1 ))
    fi
  done <<< "$pairs"
  echo "episode $name (seed $(jq -r .seed "$episode/episode.json")): $ok of $n within 1 s"
  found=$((found + ok)); total=$((total + n))
done
for phase in approach pre_grasp descend grasp lift transport place release retreat; do
  echo "  $phase: ${phase_found[$phase]:-0} of ${phase_total[$phase]:-0}"
done
echo "demo-phases: $found of $total (object, phase) within 1 s of their labels"
