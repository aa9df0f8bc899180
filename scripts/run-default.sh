#!/usr/bin/env bash
# The README's main command: installs and builds (scripts/setup.sh), then runs the main job on
# the bundled defaults. Today that is `vbc detect` on the bundled real image (ViSP's AprilTag
# test image, 12 tags of 0.053 m): JSON Lines and an annotated copy under out/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
"$root/scripts/setup.sh" "$build_dir"
out="$root/out"
mkdir -p "$out"
data="$root/assets/testdata/perception"
"$root/$build_dir/bin/vbc" detect "$data/AprilTag.pgm" --camera "$data/AprilTag.xml" \
  --tag-size 0.053 --json "$out/detect.jsonl" --annotate "$out/detect.png"
echo "wrote $out/detect.jsonl (one JSON object per frame) and $out/detect.png (annotated image)"
