#!/usr/bin/env bash
# The first command of the README: sets up and builds brickkit, then runs a kit in the
# simulated cell with defaults (2 red and 2 blue bricks from the course project's first
# demonstration) and says where its outputs went.
# Usage: tools/demo.sh [SCENE] [SEED] [extra brickkit run flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-scenes/demo1_simple.yaml}
seed=${2:-1}
shift $(( $# > 2 ? 2 : $# ))
tools/build.sh
out=out/$(basename "$scene" .yaml)_seed$seed
rm -rf "$out"
mkdir -p "$out"
status=0
./build/brickkit run --scene "$scene" --seed "$seed" --red 2 --blue 2 \
  --report "$out/report.json" --video "$out/run.mp4" --frames "$out/frames" "$@" || status=$?
./build/brickkit render --scene "$scene" --seed "$seed" --out "$out/overhead.png" \
  --truth "$out/truth.json" --camera-out "$out/camera.yaml"
echo
echo "brickkit demo: $scene, seed $seed (exit $status: 0 = kit fulfilled)"
echo "  run report          $out/report.json"
echo "  video               $out/run.mp4 (overhead and side views)"
echo "  detection frames    $out/frames/"
echo "  first image, truth  $out/overhead.png, $out/truth.json, $out/camera.yaml"
exit $status
