#!/usr/bin/env bash
# Held-out evaluation of the learned policy beside the expert (BENCHMARKS.md, "Generalisation"):
# `vbc sim` on each scenario with each policy over the same seeds, then one table of success,
# the share of phase transitions the CNN decided, and the median episode time.
#
# The seeds must be ones no training or debugging used: the bundled model was trained on
# family_train seeds 1000.. and checked on 2000..; pick others (default 3000..).
#
# Environment (defaults in brackets):
#   VBC_BUILD_DIR [build]   where bin/vbc is
#   OUT [<build>/eval-families]  one JSON report per scenario and policy, and summary.md
#   SCENARIOS [sort3 sort3_variant heldout_palette heldout_layout]  names in assets/scenarios
#   POLICIES [learned expert]   learned = the model in MODEL, expert = the visual servo
#   MODEL [assets/models/default]  EPISODES [20]  SEED [3000]  JOBS [2]
#   EXTRA []                extra `vbc sim` options, e.g. --no-fallback (then name OUT apart)
# A report already in OUT is kept (a rerun resumes); delete it to measure again.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
vbc="$root/$build_dir/bin/vbc"
out="${OUT:-$root/$build_dir/eval-families}"
scenarios="${SCENARIOS:-sort3 sort3_variant heldout_palette heldout_layout}"
policies="${POLICIES:-learned expert}"
model="${MODEL:-$root/assets/models/default}"
episodes="${EPISODES:-20}"
seed="${SEED:-3000}"
jobs="${JOBS:-2}"
extra="${EXTRA:-}"

[[ -x "$vbc" ]] || { echo "no $vbc: build first (scripts/setup.sh)" >&2; exit 1; }
mkdir -p "$out"
export OMP_WAIT_POLICY=PASSIVE

for s in $scenarios; do
  for p in $policies; do
    report="$out/${s}_${p}.json"
    [[ -f "$report" ]] && { echo "kept $report"; continue; }
    policy=$p
    [[ $p == learned ]] && policy=$model
    echo "$s, $p: $episodes episodes from seed $seed"
    # shellcheck disable=SC2086  # EXTRA is a list of options
    "$vbc" sim --scenario "$root/assets/scenarios/$s.yaml" --policy "$policy" --episodes "$episodes" \
      --seed "$seed" --jobs "$jobs" $extra --json "$report.partial" >"$out/${s}_${p}.log" 2>&1 || true
    [[ -f "$report.partial" ]] || { echo "failed: see $out/${s}_${p}.log" >&2; exit 1; }
    mv "$report.partial" "$report"
  done
done

{
  echo "| scenario | policy | success | CNN-decided transitions | median episode [s simulated] |"
  echo "|---|---|---|---|---|"
  for s in $scenarios; do
    for p in $policies; do
      jq -r --arg s "$s" --arg p "$p" '
        def median: sort | if length == 0 then null elif length % 2 == 1 then .[length / 2 | floor]
                           else (.[length / 2 - 1] + .[length / 2]) / 2 end;
        ([.episodes_detail[].duration_s] | median) as $m
        | (.learned.phase_transitions // null) as $t
        | "| \($s) | \($p) | \(.successes) / \(.episodes) | "
          + (if $t then "\($t.cnn) of \($t.cnn + $t.fallback) (\((100 * $t.cnn / ([$t.cnn + $t.fallback, 1] | max)) | floor) %)" else "-" end)
          + " | \($m * 10 | round / 10) |"' "$out/${s}_${p}.json"
    done
  done
} | tee "$out/summary.md"
