#!/usr/bin/env bash
# The CNN on real photographs beside raw-pixel baselines (BENCHMARKS.md, "real photographs"):
# installs Debian's dataset-fashion-mnist (70,000 28x28 grey product photographs in MNIST's
# IDX format), trains each preset at its defaults under /usr/bin/time, and evaluates it on the
# held-out test part (t10k, never used for training or tuning) with `vbc eval --baseline`:
# the nearest class mean and an RBF SVM on raw pixels, fitted on the model's own training
# split. Prints one table (also OUT/summary.md).
#
# Environment (defaults in brackets):
#   VBC_BUILD_DIR [build]   where bin/vbc is
#   DATA [/usr/share/datasets/fashion-mnist]  any IDX, CIFAR-10 or ImageFolder pair of parts
#   OUT [<build>/bench-photos]  models, logs, eval JSON, summary.md
#   PRESETS [fast paper]    one model per preset, each with `vbc train`'s defaults
#   EXTRA []                extra `vbc train` options for every preset (then name OUT apart)
#   SVM_MAX_TRAIN [0]       fit the SVM on at most this many samples (0 = the whole split)
# A model already in OUT is kept (a rerun resumes); delete it to measure again.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
vbc="$root/$build_dir/bin/vbc"
data="${DATA:-/usr/share/datasets/fashion-mnist}"
out="${OUT:-$root/$build_dir/bench-photos}"
presets="${PRESETS:-fast paper}"
extra="${EXTRA:-}"
svm_max="${SVM_MAX_TRAIN:-0}"

if [[ "$data" == /usr/share/datasets/fashion-mnist && ! -d "$data" ]]; then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends dataset-fashion-mnist time
fi
[[ -x "$vbc" ]] || { echo "no $vbc: build first (scripts/setup.sh)" >&2; exit 1; }
mkdir -p "$out"
export OMP_WAIT_POLICY=PASSIVE

baseline_done=""
for p in $presets; do
  model="$out/$p"
  if [[ ! -f "$model/model.json" ]]; then
    echo "train $p on $data"
    # shellcheck disable=SC2086  # EXTRA is a list of options
    /usr/bin/time -v -o "$out/$p.time" "$vbc" train --data "$data" --arch "$p" $extra --out "$model" \
      >"$out/$p.train.log" 2>&1 || { echo "failed: see $out/$p.train.log" >&2; exit 1; }
  fi
  # The baselines once, on the first preset's split (every preset splits with the same seed).
  args=()
  [[ -z "$baseline_done" ]] && args=(--baseline --svm-max-train "$svm_max")
  if [[ ! -f "$out/$p.eval.json" ]]; then
    echo "eval $p${args:+ with the baselines}"
    "$vbc" eval --model "$model" --data "$data" "${args[@]}" --json "$out/$p.eval.json.partial" \
      >"$out/$p.eval.log" 2>&1 || { echo "failed: see $out/$p.eval.log" >&2; exit 1; }
    mv "$out/$p.eval.json.partial" "$out/$p.eval.json"
  fi
  baseline_done=1
done

python3 - "$out" $presets <<'PY' | tee "$out/summary.md"
import json, os, re, sys
out, presets = sys.argv[1], sys.argv[2:]
def peak_mb(f):
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(f).read())
    return int(m.group(1)) / 1024 if m else float("nan")
def wall(f):
    m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (?:(\d+):)?(\d+):([\d.]+)", open(f).read())
    return (int(m.group(1) or 0) * 3600 + int(m.group(2)) * 60 + float(m.group(3))) if m else float("nan")
print("| classifier | held-out accuracy | training [s wall] | peak memory [MB] | model [MB] | parameters | input |")
print("| --- | --- | --- | --- | --- | --- | --- |")
base = None
for p in presets:
    ev = json.load(open(f"{out}/{p}.eval.json"))
    m = json.load(open(f"{out}/{p}/metrics.json"))
    info = json.load(open(f"{out}/{p}/model.json"))
    size = os.path.getsize(f"{out}/{p}/model.onnx") / 1e6
    cfg = m["config"]
    print(f"| vbc {p} ({len(m['epochs'])} epochs) | {100 * ev['accuracy']:.2f} % | {wall(f'{out}/{p}.time'):.0f} | "
          f"{peak_mb(f'{out}/{p}.time'):.0f} | {size:.2f} | {m['parameters']:,} | "
          f"{info['input_size']}x{info['input_size']}x{info.get('channels', 3)} |")
    base = base or ev.get("baselines")
for b in base or []:
    extra = f", C {b['svm']['c']:g}, gamma {b['svm']['gamma']:.4g}" if "svm" in b else ""
    print(f"| {b['classifier']} on raw pixels ({b['train_samples']} samples{extra}) | {100 * b['accuracy']:.2f} % | "
          f"{b['fit_seconds']:.0f} (fit) | | | | |")
PY
