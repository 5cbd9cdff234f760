#!/usr/bin/env bash
# The main job: a sentence in, a BVH out, with the bundled default model; then a picture of it.
set -euo pipefail
out=${1:-build/demo}
bin=build/phasefusion
mkdir -p "$out"
start=$(date +%s%N)
"$bin" generate "a person walks forward" --seconds 10 -o "$out/walk.bvh"
end=$(date +%s%N)
"$bin" generate "a person walks forward" --seconds 10 -o "$out/walk.json" --no-progress > /dev/null
"$bin" render --in "$out/walk.json" --out "$out/walk.png"
"$bin" info "$out/walk.bvh"
ms=$(((end - start) / 1000000))
printf 'demo: %s (10 s of motion, SMPL-22 skeleton, 20 fps) in %d.%03d s; provenance %s; picture %s\n' \
    "$out/walk.bvh" $((ms / 1000)) $((ms % 1000)) "$out/walk.bvh.json" "$out/walk.png"
