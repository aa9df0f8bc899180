#!/usr/bin/env bash
# Installs the Debian packages, builds, and runs the whole test suite (the README's test
# command; .ci/run calls it). Slow tests (label "slow") are excluded unless VBC_SLOW=1.
# Then it builds the unit tests again with ASan + LSan + UBSan (CMake preset "asan",
# build-asan/) and runs them under the sanitizers (about 15 more minutes on 2 cores,
# BENCHMARKS.md "sanitizers"); VBC_SANITIZERS=0 skips that part.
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
