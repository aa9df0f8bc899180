#!/usr/bin/env bash
# Regenerates the bundled demonstration, assets/demo/ (what `vbc run` imitates by default):
#   scene.mp4         one sort3 episode recorded with `vbc collect` (the scene camera, 640x480,
#                     30 fps), re-encoded as H.264 (OpenCV's mp4v is 8x larger) frame for frame
#   frames.csv, episode.json, dataset.json   that episode's labels: the ground truth of the task
#   camera.xml, scene.yaml, wrist_camera.xml the scene camera's intrinsics (ViSP XML), the scene
#                     registry and the wrist camera, as the scenario implies them
#                     (`vbc run --export-inputs`)
#   wrist.mp4         the wrist camera while `vbc run` executes the demo in simulation: the
#                     input of `vbc run --replay`
# The demonstrator is the scripted expert (ground-truth poses), so the demonstration itself is
# correct; the seed is not one the default model was trained on (scripts/make-default-model.sh).
#
# Environment (defaults in brackets): VBC_BUILD_DIR [build], SEED [0], WORK [<build>/demo].
# Needs ffmpeg with libx264. About 4 minutes on 2 cores; run it under `nice` on a shared machine.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VBC_BUILD_DIR:-build}"
vbc="$root/$build_dir/bin/vbc"
seed="${SEED:-0}"
work="${WORK:-$root/$build_dir/demo}"
scenario="$root/assets/scenarios/sort3.yaml"
dest="$root/assets/demo"

command -v ffmpeg >/dev/null || { echo "make-demo: ffmpeg is needed (apt-get install ffmpeg)" >&2; exit 1; }
[[ -x "$vbc" ]] || { echo "make-demo: $vbc not found (build first, or set VBC_BUILD_DIR)" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work" "$dest"

"$vbc" collect --scenario "$scenario" --policy scripted --episodes 1 --seed "$seed" --out "$work/data"
episode="$work/data/episodes/000000"
grep -q '"success": true' "$episode/episode.json" || { echo "make-demo: seed $seed was not a success" >&2; exit 1; }

encode() {  # H.264, every frame kept (-fps_mode passthrough), no audio
  ffmpeg -loglevel error -y -i "$1" -c:v libx264 -preset slow -crf 26 -pix_fmt yuv420p \
    -fps_mode passthrough -an "$2"
}
encode "$episode/scene.mp4" "$dest/scene.mp4"
cp "$episode/frames.csv" "$episode/episode.json" "$work/data/dataset.json" "$dest/"
"$vbc" run --scenario "$scenario" --export-inputs "$dest"

# The wrist camera of the execution, for --replay (exit code 3 = a step failed: still a video).
"$vbc" run --video "$dest/scene.mp4" --camera "$dest/camera.xml" --scene "$dest/scene.yaml" \
  --scenario "$scenario" --out "$work/run" || [[ $? -eq 3 ]]
encode "$work/run/wrist.mp4" "$dest/wrist.mp4"
du -ch "$dest"/* | tail -1
echo "make-demo: wrote $dest"
