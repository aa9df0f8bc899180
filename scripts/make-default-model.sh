#!/usr/bin/env bash
# Rebuilds the bundled default model, assets/models/default/ (model.onnx + model.json; its
# action model, action/, with WINDOW=table EPISODES=80 EPOCHS=12 INPUT_SIZE=80
# DEST=assets/models/default/action), from
# scratch (DEST elsewhere to keep the bundled one): collects demonstrations with `vbc collect`
# on the training scene family
# (assets/scenarios/family_train.yaml: 1-3 objects, colours over the hue circle but two bands,
# distractors, moved bins and camera; the expert holds 0.5 s at each goal under the next phase's
# label, `vbc collect --goal-dwell`'s default), trains the fast preset with `vbc train` on the
# class-agnostic object windows the recorder labels, checks it on separately collected
# held-out episodes with `vbc eval`, and copies the deployable files into the assets (the
# checkpoint and plots stay in the work folder). The luminance-only window model it makes
# replaced, at this script's commit, the box model of scripted sort3 demonstrations (3d3b916).
#
# Seeds: training episodes 1000.., held-out episodes 2000..; `vbc sim` evaluations use other
# seeds (BENCHMARKS.md), so no evaluated episode was seen in training.
#
# Environment (defaults in brackets):
#   VBC_BUILD_DIR [build]        where bin/vbc is
#   WORK [<build>/default-model] data sets, the full model directory, reports
#   SCENARIO [assets/scenarios/family_train.yaml]
#   DEMONSTRATOR [expert]        expert (visual servo, the skill the learned policy runs) or
#                                scripted (ground-truth waypoints, faster)
#   EPISODES [60]  TEST_EPISODES [6]  JOBS [2] parallel collectors
#   EPOCHS [8]  INPUT_SIZE [64]  THREADS [2]  ROI_MARGIN [0] (the window has its own context)
#   DWELL [0.5]                  the expert's hold at each goal, under the next phase's label
#                                (`vbc collect --goal-dwell`)
#   LOOKAHEAD [0.3]              the action head learns the phase this many seconds ahead
#                                (`vbc train --action-lookahead`): with the goal dwell, the
#                                frames at and just before a goal name the next phase
#   WINDOW [tag]                 the frames' window (`vbc collect --window`): tag (moves with the
#                                tag) or table (stands on the table, up past the approaching
#                                gripper; stretched to the input)
#   GREY [1]                     1: train on luminance (`vbc train --grey`), so the model cannot
#                                tell objects by colour; 0: RGB
#   HUE [0]                      hue-rotation augmentation in degrees. Off: the family's colours
#                                already cover the hue circle except the held-out bands, which
#                                augmentation would reach.
# Run it under `nice` on a shared machine; about 20 minutes on 2 cores (11 collecting, 8 training).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
[[ "$build_dir" == /* ]] || build_dir="$root/$build_dir"
vbc="$build_dir/bin/vbc"
work="${WORK:-$build_dir/default-model}"
demonstrator="${DEMONSTRATOR:-expert}"
episodes="${EPISODES:-60}"
test_episodes="${TEST_EPISODES:-6}"
roi_margin="${ROI_MARGIN:-0}"
jobs="${JOBS:-2}"
epochs="${EPOCHS:-8}"
input_size="${INPUT_SIZE:-64}"
threads="${THREADS:-2}"
hue="${HUE:-0}"
dwell="${DWELL:-0.5}"
lookahead="${LOOKAHEAD:-0.3}"
window="${WINDOW:-tag}"
grey_flag=(); [[ "${GREY:-1}" == "1" ]] && grey_flag=(--grey)
scenario="${SCENARIO:-$root/assets/scenarios/family_train.yaml}"
dest="${DEST:-$root/assets/models/default}"
train_seed=1000
test_seed=2000

[[ -x "$vbc" ]] || { echo "no $vbc: build first (scripts/setup.sh)" >&2; exit 1; }
mkdir -p "$work"
# LibTorch's OpenMP workers spin between operations unless told otherwise (BENCHMARKS.md).
export OMP_WAIT_POLICY=PASSIVE

# Collects `count` episodes from `first` into `out` with $jobs worker processes (recorded
# seeds are skipped, so a rerun resumes).
collect() {
  local out=$1 first=$2 count=$3
  "$vbc" collect --scenario "$scenario" --policy "$demonstrator" --seed "$first" --episodes "$count" \
    $( [[ "$demonstrator" == expert ]] && echo --goal-dwell "$dwell" ) --window "$window" --jobs "$jobs" --out "$out" --json "$work/collect_$(basename "$out").json" >"$work/collect_$(basename "$out").log" 2>&1
}

echo "collecting $episodes training and $test_episodes held-out episodes ($demonstrator)"
collect "$work/train-data" "$train_seed" "$episodes"
collect "$work/test-data" "$test_seed" "$test_episodes"

echo "training the fast preset ($epochs epochs, ${input_size}x$input_size)"
rm -rf "$work/model"
"$vbc" train --data "$work/train-data" --format episodes --arch fast --input-size "$input_size" --roi-margin "$roi_margin" \
  --epochs "$epochs" --patience 3 --seed 1 --threads "$threads" --hue-jitter "$hue" --batch 32 --lr 0.001 --shift 4 \
  --action-lookahead "$lookahead" "${grey_flag[@]}" \
  --out "$work/model" >"$work/train.log" 2>&1 || true  # batch, lr, shift: the bundled models', pinned
grep -aE '^(epoch [0-9]+/[0-9]+:|trained|  validation)' "$work/train.log" || true
[[ -f "$work/model/model.onnx" ]] || { echo "training failed: see $work/train.log" >&2; exit 1; }

"$vbc" eval --model "$work/model" --data "$work/test-data" --json "$work/eval.json"

# Deployable files only, with where the demonstrations came from.
mkdir -p "$dest"
cp "$work/model/model.onnx" "$dest/model.onnx"
jq --arg d "$demonstrator" --arg sc "$(basename "$scenario" .yaml)" --argjson n "$episodes" --argjson s "$train_seed" \
  --argjson tn "$test_episodes" --argjson ts "$test_seed" --slurpfile e "$work/eval.json" \
  --argjson dw "$dwell" --argjson la "$lookahead" --argjson g "$( [[ ${#grey_flag[@]} -gt 0 ]] && echo true || echo false )" --arg w "$window" \
  '. + {demonstrations: {scenario: $sc, policy: $d, episodes: $n, first_seed: $s, goal_dwell_s: $dw},
        recipe: {action_lookahead_s: $la, grey: $g, window: $w},
        held_out: {episodes: $tn, first_seed: $ts,
                   accuracy: [$e[0].heads[] | {head: .name, accuracy, samples}]}}' \
  "$work/model/model.json" >"$dest/model.json"
# The bundled model reads the phase with its own action model (model.json "action_model"),
# a table-window network made by this script with WINDOW=table EPISODES=80 EPOCHS=12
# INPUT_SIZE=80 DEST=assets/models/default/action; kept when the object-window one is rebuilt.
if [[ -f "$dest/action/model.json" ]]; then
  jq '. + {action_model: "action"}' "$dest/model.json" >"$dest/model.json.tmp" && mv "$dest/model.json.tmp" "$dest/model.json"
fi
echo "wrote $dest (model.onnx $(du -h "$dest/model.onnx" | cut -f1)); full model in $work/model"
