#!/usr/bin/env bash
# Installs the Debian packages, builds, and runs the whole test suite (the README's test
# command; .ci/run calls it). Slow tests (label "slow") are excluded unless VBC_SLOW=1.
# With VBC_SANITIZERS=1 it then builds the unit tests again with ASan + LSan + UBSan (CMake
# preset "asan", build-asan/) and runs them under the sanitizers. Off by default: that build
# alone takes longer on 2 cores than CI's time allows (BENCHMARKS.md, "sanitizers").
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
"$root/scripts/setup.sh" "$build_dir"
cd "$root/$build_dir"
exclude=(-LE slow)
[[ "${VBC_SLOW:-0}" == "1" ]] && exclude=()
ctest --output-on-failure -j "$(nproc)" "${exclude[@]}" --timeout 900

if [[ "${VBC_SANITIZERS:-0}" == "1" ]]; then
  cd "$root"
  echo "[test] the unit tests again under ASan + LSan + UBSan (build-asan/)"
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j "$(nproc)" --target vbc_unit_tests
  ctest --preset asan -L unit -j "$(nproc)"
fi
