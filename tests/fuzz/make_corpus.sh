#!/usr/bin/env bash
# Rebuilds the seed corpora tests/fuzz/corpus/<target>/ from the real files in assets/ (and the
# few formats assets/ has no file of, written here from the assets' values). Small on purpose:
# the corpora are committed, and a fuzzer mutates small seeds faster. Needs ffmpeg (in
# scripts/setup.sh's packages) for the image and video seeds.
# Usage: tests/fuzz/make_corpus.sh     (replaces every corpus/<target>/)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
a="$root/assets"
out="$here/corpus"
rm -rf "$out"
mkdir -p "$out"/{scenario,registry,board,camera_xml,camera_yaml,frames_csv,dataset_json,episode_json,model_json,cifar10,urdf,image,video}

cp "$a"/scenarios/*.yaml "$a"/testdata/sim/{overlapping,unknown_key,unreachable_bin}.yaml "$out/scenario/"
cp "$a/demo/scene.yaml" "$out/registry/demo_scene.yaml"
cp "$a/testdata/perception/registry.yaml" "$out/registry/perception_registry.yaml"
cp "$a/demo/camera.xml" "$out/camera_xml/demo_camera.xml"
cp "$a/demo/wrist_camera.xml" "$out/camera_xml/demo_wrist_camera.xml"
cp "$a/testdata/perception/AprilTag.xml" "$out/camera_xml/perception_AprilTag.xml"
cp "$a/arm/vbc_arm.urdf" "$a"/testdata/sim/*.urdf "$out/urdf/"
for m in "$a"/models/*/; do cp "$m/model.json" "$out/model_json/$(basename "$m").json"; done
cp "$a/demo/dataset.json" "$out/dataset_json/demo.json"
cp "$a/testdata/policy/episodes_min/dataset.json" "$out/dataset_json/episodes_min.json"
cp "$a/demo/episode.json" "$out/episode_json/demo.json"
ep="$a/testdata/policy/episodes_min/episodes"
for e in "$ep"/*/; do
  n=$(basename "$e")
  cp "$e/episode.json" "$out/episode_json/episodes_min_$n.json"
  cp "$e/frames.csv" "$out/frames_csv/episodes_min_$n.csv"
done
# The demo's frames.csv is 300 KB: its header and first rows carry every column kind.
head -n 6 "$a/demo/frames.csv" > "$out/frames_csv/demo_head.csv"

# Camera YAML: assets/ has none, so the demo camera's intrinsics as ROS camera_info (plumb_bob)
# and as OpenCV's calibration output (K, D), the two forms load_camera_file reads.
cam_value() { sed -n "s:.*<$1>\(.*\)</$1>.*:\1:p" "$a/demo/camera.xml" | head -n 1; }
px=$(cam_value px); py=$(cam_value py); u0=$(cam_value u0); v0=$(cam_value v0)
w=$(cam_value image_width); h=$(cam_value image_height)
cat > "$out/camera_yaml/demo_camera_info.yaml" <<YAML
image_width: $w
image_height: $h
camera_name: scene
camera_matrix: {rows: 3, cols: 3, data: [$px, 0, $u0, 0, $py, $v0, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [-0.05, 0, 0, 0, 0]}
YAML
cat > "$out/camera_yaml/demo_opencv.yaml" <<YAML
K: [$px, 0, $u0, 0, $py, $v0, 0, 0, 1]
D: [0, 0, 0, 0, 0]
YAML

# Board YAML: assets/ has none (vbc board writes them beside the PNG); one of each type, in the
# layout save_board_file writes.
cat > "$out/board/apriltag.yaml" <<'YAML'
# vbc calibration board (metres); board frame: origin at the first feature, x along a row, y up, z out of the board
type: apriltag
rows: 2
cols: 3
family: 36h11
first_id: 0
tag_size: 0.04
spacing: 0.01
ids:
  - [0, 1, 2]
  - [3, 4, 5]
pitch: 0.05
dpi: 300
YAML
printf 'type: chessboard\nrows: 6\ncols: 9\nsquare: 0.025\npitch: 0.025\ndpi: 300\n' > "$out/board/chessboard.yaml"
printf 'type: circles\nrows: 4\ncols: 5\nspacing: 0.02\npitch: 0.02\ndpi: 300\n' > "$out/board/circles.yaml"

# CIFAR-10 (see cifar10_fuzz.cpp for the first byte): a record is a label byte and 32x32x3
# pixel bytes. Mode 1 tiles two records into a full batch, mode 3 adds batches.meta.txt.
record() {  # LABEL: one record, pixels a byte ramp
  printf '%b' "$(printf '\\x%02x' "$1")"
  for ((i = 0; i < 3072; i += 256)); do printf '%b' "$(printf '\\x%02x' $(seq 0 255))"; done
}
{ printf '\x01'; record 3; record 7; } > "$out/cifar10/tiled_two_records.bin"
{ printf '\x03'; printf 'airplane|automobile|bird|cat|deer|dog|frog|horse|ship|truck\n'; record 9; } \
  > "$out/cifar10/tiled_with_meta.bin"
{ printf '%b' '\x00'; record 0; } > "$out/cifar10/one_record_raw.bin"

# Images and videos: the first frames of the demo's own recordings, scaled down.
ff() { ffmpeg -nostdin -hide_banner -loglevel error -y "$@"; }
first="-vf scale=32:24 -frames:v 1"
for ext in png jpg bmp pgm ppm tiff webp; do
  ff -i "$a/demo/scene.mp4" $first "$out/image/scene.$ext" 2>/dev/null || echo "[corpus] no $ext encoder"
done
ff -i "$a/demo/wrist.mp4" $first "$out/image/wrist.png"
cp "$ep/000000/scene.mp4" "$out/video/episodes_min_000000.mp4"
ff -i "$a/demo/scene.mp4" -vf scale=32:24 -frames:v 3 -c:v mpeg4 "$out/video/scene_mpeg4.avi"
ff -i "$a/demo/scene.mp4" -vf scale=32:24 -frames:v 3 -c:v mjpeg "$out/video/scene_mjpeg.mkv"
ff -i "$a/demo/scene.mp4" -vf scale=32:24 -frames:v 3 -c:v libx264 -pix_fmt yuv420p "$out/video/scene_h264.mp4"

du -sh "$out"
for d in "$out"/*/; do printf '  %-14s %3d files %6d bytes\n' "$(basename "$d")" "$(ls "$d" | wc -l)" "$(cat "$d"/* | wc -c)"; done

# Dictionaries (libFuzzer -dict): the keys the seeds use plus the format's syntax, so that
# mutations spell field names the loaders look up.
dict="$here/dict"
mkdir -p "$dict"
keys() {  # PATTERN FILES...: each distinct key once, as a dictionary line
  local pattern="$1"; shift
  grep -ohE "$pattern" "$@" | sed -E 's/^[^A-Za-z_]*//; s/[^A-Za-z0-9_]*$//' | sort -u |
    sed 's/.*/"&"/'
}
yaml_syntax() { printf '%s\n' '"- "' '": "' '"{"' '"}"' '"["' '"]"' '", "' '"&a "' '"*a"' '"!!str "' \
  '"---"' '"|\x0a"' '"\x0a  "' '"~"' '".nan"' '".inf"' '"-.inf"' '"1e308"' '"-1"' '"0x7fffffff"'; }
for t in scenario registry board camera_yaml; do
  { echo "# $t: keys of corpus/$t/ and YAML syntax (make_corpus.sh)"; yaml_syntax
    keys '^ *-? *[A-Za-z_][A-Za-z0-9_]*:|[{,] *[A-Za-z_][A-Za-z0-9_]*:' "$out/$t"/*; } > "$dict/$t.dict"
done
for t in dataset_json episode_json model_json; do
  { echo "# $t: keys of corpus/$t/ and JSON syntax (make_corpus.sh)"
    printf '%s\n' '"{"' '"}"' '"["' '"]"' '":"' '","' '"\""' '"null"' '"true"' '"false"' '"-0"' \
      '"1e400"' '"18446744073709551616"' '"-1"' '"\\u0000"'
    keys '"[A-Za-z_][A-Za-z0-9_]*" *:' "$out/$t"/*; } > "$dict/$t.dict"
done
{ echo "# camera_xml: tags of corpus/camera_xml/ and XML syntax (make_corpus.sh)"
  printf '%s\n' '"<?xml version=\"1.0\"?>"' '"<!--"' '"-->"' '"</"' '"/>"' '"<![CDATA["' '"]]>"' '"&amp;"' \
    '"perspectiveProjWithoutDistortion"' '"perspectiveProjWithDistortion"'
  grep -ohE '<[a-z_0-9]+>' "$out/camera_xml"/* | sort -u | sed 's/.*/"&"/'; } > "$dict/camera_xml.dict"
{ echo "# frames_csv: the header's columns and CSV syntax (make_corpus.sh)"
  printf '%s\n' '","' '"\x0a"' '"\x0d\x0a"' '"nan"' '"inf"' '"-1"' '"1e9"' '"1e10"' '"q_6"' '"dq_6"'
  head -n 1 "$out/frames_csv/demo_head.csv" | tr ',' '\n' | sed 's/.*/"&"/'; } > "$dict/frames_csv.dict"
{ echo "# urdf: elements and attributes of corpus/urdf/ (make_corpus.sh)"
  printf '%s\n' '"<?xml version=\"1.0\"?>"' '"</"' '"/>"' '"=\""' '"revolute"' '"continuous"' \
    '"prismatic"' '"fixed"' '"floating"' '"planar"' '"mimic"' '"package://"' '"file://"'
  grep -ohE '<[a-z_]+|[a-z_]+="' "$out/urdf"/* | sort -u | sed 's/"/\\"/g; s/.*/"&"/'; } > "$dict/urdf.dict"
echo "[corpus] dictionaries: $(ls "$dict" | tr '\n' ' ')"
