#!/usr/bin/env bash
# Installs the Debian packages, builds, and runs the whole test suite (the README's test
# command; .ci/run calls it). Slow tests (label "slow") are excluded unless VBC_SLOW=1.
# Then it builds the unit tests again with ASan + LSan + UBSan (CMake preset "asan",
# build-asan/) and runs them under the sanitizers (about 15 more minutes on 2 cores,
# BENCHMARKS.md "sanitizers"); VBC_SANITIZERS=0 skips that part.
# Last, the libFuzzer targets (CMake preset "fuzz", clang, build-fuzz/; docs/fuzzing.md): it
# builds them, replays their seed corpora and every crash input found so far (ctest --preset
# fuzz), then fuzzes each target for VBC_FUZZ_SECONDS (default 10) seconds with
# scripts/fuzz.sh, one target per core (RELIABILITY.md has the measured cost: 3 to 8 minutes
# on 2 cores); VBC_FUZZING=0 skips that part.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
"$root/scripts/setup.sh" "$build_dir"
cd "$root/$build_dir"
exclude=(-LE slow)
[[ "${VBC_SLOW:-0}" == "1" ]] && exclude=()
ctest --output-on-failure -j "$(nproc)" "${exclude[@]}" --timeout 900

if [[ "${VBC_SANITIZERS:-1}" == "1" ]]; then
  cd "$root"
  echo "[test] the unit tests again under ASan + LSan + UBSan (build-asan/)"
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j "$(nproc)" --target vbc_unit_tests
  ctest --preset asan -L unit -j "$(nproc)"
fi

if [[ "${VBC_FUZZING:-1}" == "1" ]]; then
  cd "$root"
  echo "[test] the fuzz targets: replay of corpora and regressions, then a short run of each (build-fuzz/)"
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j "$(nproc)"
  ctest --preset fuzz -j "$(nproc)"
  rm -rf "$root/build-fuzz/fuzz-runs/ci"
  VBC_FUZZ_NO_BUILD=1 VBC_FUZZ_PARALLEL="$(nproc)" VBC_FUZZ_OUT="$root/build-fuzz/fuzz-runs/ci" VBC_FUZZ_SEED=1 \
    "$root/scripts/fuzz.sh" "${VBC_FUZZ_SECONDS:-10}"
fi
