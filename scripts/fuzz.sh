#!/usr/bin/env bash
# Builds the libFuzzer targets (CMake preset "fuzz", build-fuzz/) and runs each for a stated time,
# one after the other, niced: the fuzzing benchmark of RELIABILITY.md and the short fuzz stage of
# scripts/test.sh. docs/fuzzing.md says how to read and extend it.
#
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
#   SECONDS_PER_TARGET  libFuzzer -max_total_time for each target (default 60)
#   TARGET              names of tests/fuzz/<name>_fuzz.cpp (default: every target)
# Environment:
#   VBC_FUZZ_OUT        where the run writes (default build-fuzz/fuzz-runs/<UTC time>):
#                         summary.json, summary.md  one row per target (the table)
#                         logs/<target>.log         libFuzzer's output
#                         crashes/<target>/         crash-*, timeout-*, leak-*, oom-* inputs
#                                                   (and slow-unit-*, not counted as crashes)
#                         new/<target>/             units the run added (never the committed
#                                                   corpus: copy the ones worth keeping)
#   VBC_FUZZ_NO_BUILD=1 use build-fuzz/ as it is
#   VBC_FUZZ_JOBS       build jobs (default nproc)
#   VBC_FUZZ_PARALLEL   targets fuzzed at once (default 1)
#   VBC_FUZZ_SEED       libFuzzer -seed (default: random): CI fixes it, so that its short run
#                       takes the same mutations every time and a new finding is not luck
# Exit status: 0 when no target crashed, hung or leaked; 1 otherwise (the table says which).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]" >&2; exit 2; }

fuzz_dir="$root/tests/fuzz"
targets=("$@")
if (( ${#targets[@]} == 0 )); then
  for f in "$fuzz_dir"/*_fuzz.cpp; do n="$(basename "$f")"; targets+=("${n%_fuzz.cpp}"); done
fi
for t in "${targets[@]}"; do
  [[ -f "$fuzz_dir/${t}_fuzz.cpp" ]] || { echo "[fuzz] no target '$t' (tests/fuzz/${t}_fuzz.cpp)" >&2; exit 2; }
done

if [[ "${VBC_FUZZ_NO_BUILD:-0}" != "1" ]]; then
  # clang-14 and libclang-rt-14-dev (libFuzzer, the sanitizer runtimes) are in setup.sh's list.
  "$root/scripts/setup.sh" --deps-only
  (cd "$root" && cmake --preset fuzz >/dev/null &&
    nice -n 10 cmake --build --preset fuzz -j "${VBC_FUZZ_JOBS:-$(nproc)}")
fi

out="${VBC_FUZZ_OUT:-$root/build-fuzz/fuzz-runs/$(date -u +%Y%m%dT%H%M%SZ)}"
mkdir -p "$out/logs" "$out/crashes" "$out/new"
# The sanitizer options of the fuzz test preset: leaks count as findings.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}"
# OpenCV's own bound on an image's pixels (read once, when OpenCV loads; 2^30 by default) set to
# vbc's (kMaxImagePixels, app/io/image_header.hpp), for the formats whose header vbc does not read.
export OPENCV_IO_MAX_IMAGE_PIXELS="${OPENCV_IO_MAX_IMAGE_PIXELS:-67108864}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0}"

# One target: its log, crash inputs and new units under $out, its row of the table in
# $out/rows/<target> (target|seconds|wall|execs|exec/s|cov|ft|corpus|crashes|exit).
run_target() {
  local t="$1"
  local bin="$root/build-fuzz/bin/fuzz/fuzz_$t" log="$out/logs/$t.log"
  mkdir -p "$out/crashes/$t" "$out/new/$t"
  local inputs=("$out/new/$t" "$fuzz_dir/corpus/$t")
  [[ -d "$fuzz_dir/regressions/$t" ]] && inputs+=("$fuzz_dir/regressions/$t")
  local opts=(-max_total_time="$seconds" -print_final_stats=1 -timeout=25 -rss_limit_mb=2048
              -artifact_prefix="$out/crashes/$t/")
  [[ -f "$fuzz_dir/dict/$t.dict" ]] && opts+=(-dict="$fuzz_dir/dict/$t.dict")
  [[ -n "${VBC_FUZZ_SEED:-}" ]] && opts+=(-seed="$VBC_FUZZ_SEED")
  echo "[fuzz] $t for ${seconds}s: $(date -u +%H:%M:%S)"
  local start rc=0
  start=$(date +%s)
  nice -n 15 "$bin" "${opts[@]}" "${inputs[@]}" >"$log" 2>&1 || rc=$?
  local wall=$(( $(date +%s) - start ))
  stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -n 1; }
  local execs eps last cov ft corp crashes
  execs="$(stat number_of_executed_units)"; eps="$(stat average_exec_per_sec)"
  # The last status line: "#N  DONE|pulse|NEW  cov: C ft: F corp: U/S ..."
  last="$(grep -E '^#[0-9]+' "$log" | grep -E ' cov: ' | tail -n 1 || true)"
  cov="$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")"
  ft="$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")"
  corp="$(sed -n 's/.* corp: \([0-9]*\/[0-9A-Za-z]*\).*/\1/p' <<<"$last")"
  # slow-unit-* files (an input past 10 s, e.g. on a loaded machine) are kept but are not crashes.
  crashes=$(find "$out/crashes/$t" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
            -o -name 'oom-*' \) | wc -l)
  echo "[fuzz] $t: rc $rc, ${wall}s, ${execs:-?} execs (${eps:-?}/s), cov ${cov:-?}, ft ${ft:-?}, corpus ${corp:-?}, crashes $crashes"
  echo "$t|$seconds|$wall|${execs:-0}|${eps:-0}|${cov:-0}|${ft:-0}|${corp:-0}|$crashes|$rc" > "$out/rows/$t"
}

for t in "${targets[@]}"; do
  [[ -x "$root/build-fuzz/bin/fuzz/fuzz_$t" ]] || { echo "[fuzz] fuzz_$t is not built" >&2; exit 2; }
done
mkdir -p "$out/rows"
# VBC_FUZZ_PARALLEL targets at a time (default 1, what the benchmark uses; CI's short run uses
# one per core).
parallel="${VBC_FUZZ_PARALLEL:-1}"
for t in "${targets[@]}"; do
  while (( $(jobs -rp | wc -l) >= parallel )); do wait -n || true; done
  run_target "$t" &
done
wait

status=0
rows=()
for t in "${targets[@]}"; do
  r="$(cat "$out/rows/$t")"
  rows+=("$r")
  IFS='|' read -r _ _ _ _ _ _ _ _ crashes rc <<<"$r"
  if (( rc != 0 || crashes != 0 )); then status=1; fi
done

# The table, as JSON and as Markdown.
{
  echo "{"
  echo "  \"seconds_per_target\": $seconds, \"host\": \"$(hostname)\", \"cores\": $(nproc),"
  echo "  \"date_utc\": \"$(date -u +%Y-%m-%dT%H:%M:%SZ)\", \"commit\": \"$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)\","
  echo "  \"targets\": ["
  sep=""
  for r in "${rows[@]}"; do
    IFS='|' read -r t s w e p c f k x rc <<<"$r"
    printf '%s    {"target": "%s", "max_total_time_s": %s, "wall_s": %s, "executions": %s, "exec_per_s": %s, "cov": %s, "features": %s, "corpus": "%s", "crashes": %s, "exit": %s}' \
      "$sep" "$t" "$s" "$w" "$e" "$p" "$c" "$f" "$k" "$x" "$rc"
    sep=$',\n'
  done
  printf '\n  ]\n}\n'
} > "$out/summary.json"
{
  echo "| target | seconds | executions | exec/s | cov | features | corpus (units/bytes) | crashes | exit |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
  for r in "${rows[@]}"; do
    IFS='|' read -r t s w e p c f k x rc <<<"$r"
    echo "| $t | $w | $e | $p | $c | $f | $k | $x | $rc |"
  done
} > "$out/summary.md"
cat "$out/summary.md"
echo "[fuzz] summary: $out/summary.md and summary.json; crash inputs under $out/crashes/"
exit $status
