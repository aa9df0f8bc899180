#!/usr/bin/env bash
# Builds vbc's Debian packages (cpack -G DEB) and checks the runtime package on a clean Debian 12:
# a fresh minbase chroot made by mmdebstrap from this machine's apt sources, where
# `apt-get install ./vbc_<version>_amd64.deb` must pull every dependency in from its control
# file alone, and `vbc run` (the bundled demo, simulation included) must succeed from /usr.
# Needs root (chroot) and the Debian mirror; takes several minutes (it downloads LibTorch,
# OpenCV, ViSP and Simbody into the chroot).
# Usage: scripts/test-deb.sh [BUILD_DIR]     environment: KEEP=1 keeps the chroot
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/${1:-build}"
[[ -x "$build/bin/vbc" ]] || { echo "test-deb: no $build/bin/vbc; run scripts/setup.sh first" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || { echo "test-deb: needs root (chroot)" >&2; exit 1; }
if ! command -v mmdebstrap >/dev/null; then
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends mmdebstrap
fi

(cd "$build" && rm -f vbc_*.deb vbc-dev_*.deb && cpack -G DEB >/dev/null)
deb="$(ls "$build"/vbc_*_amd64.deb)"
echo "[test-deb] built $(basename "$deb") and $(basename "$build"/vbc-dev_*_amd64.deb)"

work="$(mktemp -d /tmp/vbc-deb.XXXXXX)"
[[ "${KEEP:-0}" == "1" ]] || trap 'rm -rf "$work"' EXIT
sources=/etc/apt/sources.list.d/debian.sources
[[ -f "$sources" ]] || sources=/etc/apt/sources.list
start=$(date +%s)
mmdebstrap --variant=minbase --mode=root bookworm "$work/root" "$sources" \
  --customize-hook="copy-in $deb /tmp" \
  --customize-hook='chroot "$1" sh -c "apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q /tmp/vbc_*_amd64.deb"' \
  --customize-hook='chroot "$1" sh -c "cd /tmp && vbc --log-level warn run --out /tmp/run --json /tmp/run.json && ls /tmp/run"' \
  --customize-hook="copy-out /tmp/run.json $work"
report="$work/run.json"
python3 - "$report" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["video"].startswith("/usr/share/vbc/assets/"), r["video"]
assert r["model"].startswith("/usr/share/vbc/assets/"), r["model"]
print("[test-deb] vbc run in the clean chroot: video", r["video"], "model", r["model"])
PY
echo "[test-deb] passed in $(( $(date +%s) - start )) s: the package installs on a clean Debian 12 and vbc run succeeds"
