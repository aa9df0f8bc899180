#!/usr/bin/env bash
# Rebuilds the bundled default model, assets/models/default/ (model.onnx + model.json), from
# scratch: collects demonstrations with `vbc collect` on sort3, trains the fast preset with
# `vbc train`, checks it on separately collected held-out episodes with `vbc eval`, and copies
# the deployable files into the assets (the checkpoint and plots stay in the work folder).
#
# Seeds: training episodes 1000.., held-out episodes 2000..; `vbc sim` evaluations use 0..99
# (BENCHMARKS.md), so no evaluated episode was seen in training.
#
# Environment (defaults in brackets):
#   VBC_BUILD_DIR [build]        where bin/vbc is
#   WORK [<build>/default-model] data sets, the full model directory, reports
#   DEMONSTRATOR [scripted]      scripted (ground truth) or expert (visual servo)
#   EPISODES [24]  TEST_EPISODES [4]  JOBS [2] parallel collectors
#   EPOCHS [8]  INPUT_SIZE [64]  THREADS [2]
#   HUE [0]                      hue-rotation augmentation in degrees. 180 (classes by shape,
#                                not colour) was tried for sort3_variant: held-out object accuracy
#                                96.5 %, but in the loop the box lost the class vote to the pen
#                                (BENCHMARKS.md), so the bundled model keeps the colours.
# Run it under `nice` on a shared machine; about 30 minutes on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
vbc="$root/$build_dir/bin/vbc"
work="${WORK:-$root/$build_dir/default-model}"
demonstrator="${DEMONSTRATOR:-scripted}"
episodes="${EPISODES:-24}"
test_episodes="${TEST_EPISODES:-4}"
jobs="${JOBS:-2}"
epochs="${EPOCHS:-8}"
input_size="${INPUT_SIZE:-64}"
threads="${THREADS:-2}"
hue="${HUE:-0}"
scenario="$root/assets/scenarios/sort3.yaml"
dest="$root/assets/models/default"
train_seed=1000
test_seed=2000

[[ -x "$vbc" ]] || { echo "no $vbc: build first (scripts/setup.sh)" >&2; exit 1; }
mkdir -p "$work"
# LibTorch's OpenMP workers spin between operations unless told otherwise (BENCHMARKS.md).
export OMP_WAIT_POLICY=PASSIVE

# Collects `count` episodes from `first` into `out`, split over $jobs collectors (the episode
# writer lets several share one data set; recorded seeds are skipped, so a rerun resumes).
collect() {
  local out=$1 first=$2 count=$3 pids=() j
  local per=$(((count + jobs - 1) / jobs))
  for ((j = 0; j < jobs; ++j)); do
    local s=$((first + j * per)) n=$per
    ((s + n > first + count)) && n=$((first + count - s))
    ((n > 0)) || continue
    "$vbc" collect --scenario "$scenario" --policy "$demonstrator" --seed "$s" --episodes "$n" \
      --out "$out" --json "$work/collect_$(basename "$out")_$j.json" >"$work/collect_$(basename "$out")_$j.log" 2>&1 &
    pids+=($!)
  done
  for j in "${pids[@]}"; do wait "$j"; done
}

echo "collecting $episodes training and $test_episodes held-out episodes ($demonstrator)"
collect "$work/train-data" "$train_seed" "$episodes"
collect "$work/test-data" "$test_seed" "$test_episodes"

echo "training the fast preset ($epochs epochs, ${input_size}x$input_size)"
rm -rf "$work/model"
"$vbc" train --data "$work/train-data" --format episodes --arch fast --input-size "$input_size" \
  --epochs "$epochs" --patience 3 --seed 1 --threads "$threads" --hue-jitter "$hue" --out "$work/model" >"$work/train.log" 2>&1 || true
grep -aE '^(epoch [0-9]+/[0-9]+:|trained|  validation)' "$work/train.log" || true
[[ -f "$work/model/model.onnx" ]] || { echo "training failed: see $work/train.log" >&2; exit 1; }

"$vbc" eval --model "$work/model" --data "$work/test-data" --json "$work/eval.json"

# Deployable files only, with where the demonstrations came from.
mkdir -p "$dest"
cp "$work/model/model.onnx" "$dest/model.onnx"
jq --arg d "$demonstrator" --argjson n "$episodes" --argjson s "$train_seed" \
  --argjson tn "$test_episodes" --argjson ts "$test_seed" --slurpfile e "$work/eval.json" \
  '. + {demonstrations: {scenario: "sort3", policy: $d, episodes: $n, first_seed: $s},
        held_out: {episodes: $tn, first_seed: $ts,
                   accuracy: [$e[0].heads[] | {head: .name, accuracy, samples}]}}' \
  "$work/model/model.json" >"$dest/model.json"
echo "wrote $dest (model.onnx $(du -h "$dest/model.onnx" | cut -f1)); full model in $work/model"
