#!/usr/bin/env bash
# Installs the Debian packages, builds, and runs the whole test suite (the README's test
# command; .ci/run calls it). Slow tests (label "slow") are excluded unless VBC_SLOW=1.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
"$root/scripts/setup.sh" "$build_dir"
cd "$root/$build_dir"
exclude=(-LE slow)
[[ "${VBC_SLOW:-0}" == "1" ]] && exclude=()
ctest --output-on-failure -j "$(nproc)" "${exclude[@]}" --timeout 900
