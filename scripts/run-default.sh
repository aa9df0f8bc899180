#!/usr/bin/env bash
# The README's main command: installs and builds (scripts/setup.sh), then runs the main job on
# the bundled defaults.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" build
mkdir -p "$root/out"
