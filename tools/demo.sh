#!/usr/bin/env bash
# The first command of the README: sets up and builds brickkit, then renders a seeded
# cluttered scene from the overhead camera and runs perception on it. Prints where its
# outputs went. Usage: tools/demo.sh [SCENE] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-scenes/demo3_clutter.yaml}
seed=${2:-1}
tools/build.sh
out=out/$(basename "$scene" .yaml)_seed$seed
mkdir -p "$out"
./build/brickkit render --scene "$scene" --seed "$seed" --out "$out/overhead.png" \
  --depth "$out/depth.png" --truth "$out/truth.json" --camera-out "$out/camera.yaml"
./build/brickkit detect "$out/overhead.png" --camera "$out/camera.yaml" \
  --annotate "$out/detections.png" > "$out/detections.json"
echo
echo "brickkit demo: $scene, seed $seed"
echo "  overhead image      $out/overhead.png"
echo "  depth (0.1 mm PNG)  $out/depth.png"
echo "  ground truth        $out/truth.json"
echo "  camera file         $out/camera.yaml"
echo "  detections          $out/detections.json (annotated: $out/detections.png)"
